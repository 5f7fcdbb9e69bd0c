#pragma once

#include <cstdint>
#include <string>
#include <vector>

// Parameters of the radio front end: carrier, sampling, pilots, pulse, power, noise, beams per
// step, clock offset and the receiver's timing guard (the paper's Sec. IV-A setup by default).
// Static, known facts: both the measurement synthesizer and the tracker read them.
namespace canyon::radio {

/// Where the window goes at initial access and re-acquisition.
enum class AcquisitionTiming : std::uint8_t {
  /// From the receiver's own threshold detector on the acquisition search
  /// (AcquisitionDetector.h): jitter, late locks on a strong later path, misses at low SNR.
  kDetected,
  /// Evaluation only: timing_guard_s before the true first arrival (reads the truth).
  kTrueForEvaluation,
};

struct RadioOptions {
  double carrier_hz = 73e9;       ///< carrier frequency f_c, Hz, > 0
  double bandwidth_hz = 1e9;      ///< noise bandwidth B_c, Hz, > 0
  double sample_period_s = 1e-9;  ///< T_s, s, > 0 (tap spacing and pulse symbol period)
  int num_streams = 4;            ///< N_s, data streams (RF chains used), >= 1
  int num_pilots = 36;            ///< Q, pilot instances per stream, >= 1, <= hadamard_order
  int hadamard_order = 64;        ///< order of the Sylvester-Hadamard matrix, a power of 2
  /// Rows of the Hadamard matrix used as the N_s pilot streams (columns 0..Q-1 are the time
  /// instances). Size N_s, distinct, in [0, hadamard_order); orthogonal over the first Q
  /// columns iff their residues modulo 2^v (2^v = largest power of 2 dividing Q) are distinct.
  /// The default minimises the condition number of the delayed-pilot matrix S of
  /// eq. (receive_mat) for N_s = 4, Q = 36, N_d = 32 (5.9, against 11.9 for rows 0..3).
  std::vector<int> pilot_hadamard_rows = {40, 41, 34, 23};
  int num_taps = 32;                       ///< N_d, channel taps per measurement, >= 1
  double rolloff = 0.4;                    ///< raised-cosine roll-off beta, [0, 1]
  double tx_power_dbm = 45.0;              ///< P_t, dBm, finite
  double noise_temperature_k = 290.0;      ///< T in sigma^2 = k T B F, K, > 0
  double noise_figure_db = 0.0;            ///< receiver noise figure F, dB, >= 0
  bool add_noise = true;                   ///< false: noise-free measurements (tests, studies)
  int num_measurements = 40;               ///< M, precoder/combiner pairs per tracking step, >= 1
  int num_measurements_acquisition = 160;  ///< M at initial access (no prior), >= 1
  /// Receiver clock error at t = 0 is drawn from N(0, sd^2); s, >= 0.
  double clock_offset_initial_sd_s = 10e-9;
  /// Receiver clock drift rate is drawn uniformly in [-x, x] parts per million; >= 0.
  double clock_drift_ppm = 0.05;
  /// At acquisition the receiver's window starts this long before the first arrival (then
  /// rounded down to a sample of the receiver's clock); s, in [0, (N_d - 1) T_s].
  double timing_guard_s = 2e-9;
  /// How the acquisition window is placed (AcquisitionTiming).
  AcquisitionTiming acquisition_timing = AcquisitionTiming::kDetected;
  /// The acquisition search: D lags of T_s from this start on the receiver's clock; the BS's
  /// frame starts at 0 on it up to the clock error, so 1024 lags of 1 ns cover paths up to
  /// 307 m. s, finite; >= 1 lags.
  double acquisition_search_start_s = 0.0;
  int acquisition_search_lags = 1024;
  /// Probability of a false alarm somewhere in a signal-free search window, (0, 1): sets the
  /// detector's threshold from the noise statistics (AcquisitionDetector.h).
  double acquisition_false_alarm_probability = 1e-3;
  /// The detector's search-back window: the first arrival is the earliest lag above the
  /// threshold at most this long before the strongest lag; s, >= 0, used up to (N_d - 1) T_s -
  /// timing_guard_s so that the strongest path stays inside the window (28 ns + 2 ns guard in
  /// 32 taps of 1 ns).
  double acquisition_search_back_s = 28e-9;
  /// Seed of the radio's random streams (noise per step and array, clock offset); cosim
  /// derives it from the run's seed. Any value.
  std::uint64_t seed = 1;

  /// True when every field is in range; otherwise false and, when `why` is not null, a
  /// message naming the first bad field, its value and its allowed range.
  bool IsValid(std::string* why) const;

  double txPowerW() const;        ///< P_t in W
  double noiseVarianceW() const;  ///< sigma^2 = k T B 10^(F/10), W (about -84 dBm)
  double wavelength_m() const;    ///< c / f_c
};

}  // namespace canyon::radio
