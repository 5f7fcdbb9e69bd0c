#pragma once

#include <array>
#include <cstdint>
#include <limits>

#include "channel/radio/ArrayLayout.h"

// What the synthesizer knows from ground truth about the measurements it made: SNRs, the clock
// error, where the paths fell in the window. For records and metrics only; never given to the
// tracker (it is not part of Measurements).
namespace canyon::radio {

struct ArrayDiagnostics {
  int num_paths = 0;
  /// True time of tap 0, t_off = window start - clock error, s (eq. chan_mod).
  double window_offset_s = 0.0;
  /// Earliest true time of arrival, s, and its delay inside the window (t - t_off), s.
  double first_arrival_s = std::numeric_limits<double>::quiet_NaN();
  double first_arrival_in_window_s = std::numeric_limits<double>::quiet_NaN();
  /// Paths whose delay in the window is outside [0, (N_d - 1) T_s] (they still leak their
  /// pulse tails into the taps).
  int paths_outside_window = 0;
  int strongest_path = -1;  ///< index in the input of the path of largest |gain|
  /// Per-antenna SNR of the strongest path, |gain|^2 P_t / sigma^2, dB (no array gain).
  double strongest_path_snr_db = -std::numeric_limits<double>::infinity();
  /// Beamformed SNR of the strongest path, |gain|^2 P_t N_t N_r / sigma^2, dB: ideal unit-norm
  /// beams on the path at both ends (each of the N_s pilot streams carries P_t / N_s of it).
  double strongest_path_beamformed_snr_db = -std::numeric_limits<double>::infinity();
  /// Noise-free whitened signal energy over noise energy, sum |breve Y|^2 / (M N_s Q sigma^2),
  /// dB: the SNR per whitened sample that the beams actually achieved.
  double measured_snr_db = -std::numeric_limits<double>::infinity();
  /// Pairs m whose W_m^H W_m was singular (coincident beams) and was regularised.
  int regularised_combiners = 0;
  /// Acquisition from the signal (RadioOptions::acquisition_timing = detected): a search ran
  /// this step; it detected an arrival (else a miss); the detected arrival's true time minus
  /// the earliest true arrival within 20 dB of the strongest path, s; that path lies before
  /// the window's tap 0 (a late lock on a later path).
  bool acquisition_searched = false;
  bool acquisition_detected = false;
  double acquisition_timing_error_s = std::numeric_limits<double>::quiet_NaN();
  bool acquisition_late_lock = false;
};

struct MeasurementDiagnostics {
  std::int64_t step = 0;
  double clock_error_s = 0.0;  ///< receiver clock reading minus true time at this step
  std::array<ArrayDiagnostics, kNumEgoArrays> arrays;
};

}  // namespace canyon::radio
