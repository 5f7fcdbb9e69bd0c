#pragma once

#include <string>
#include <vector>

// The receiver's coarse timing at initial access and re-acquisition: a threshold detector on the
// correlator output of the acquisition search (docs/radio.md, "Acquisition timing"). Receiver
// logic: it reads the search measurement only, never a true delay.
//
// The search correlates the received acquisition signal (the initial-access beams, M pairs,
// N_s x N_s stream pairs) with the known pilots at every lag d = 0..D-1 of the search window
// (start s0 on the receiver's clock, step T_s). Its energy per lag,
//   E[d] = sum_k |z_k[d]|^2,  k over the K = M N_s^2 (pair, receive stream, pilot stream) entries,
// is, without signal, sigma_z^2 Gamma(K, 1) distributed (each z_k ~ CN(0, sigma_z^2)). The
// threshold
//   gamma = sigma_z^2 Q^-1(K, p),  p = 1 - (1 - P_FA)^(1 / D),
// (Q^-1 the inverse of the regularised upper incomplete gamma function) makes a false alarm
// somewhere in a signal-free search window as likely as P_FA. The detector takes the strongest
// lag d_max; below gamma it is a miss. Otherwise the first arrival is the earliest lag above
// max(gamma, E[d_max] / 10^(R / 10)) at most B lags before d_max: a search-back window, so that
// the strongest path stays inside the N_d-tap window placed on it (an earlier path beyond it is a
// late lock), and a floor R dB below the peak, so that the raised-cosine pulse's own tails (-27 dB
// at 2.5 T_s, -74 dB at 12 T_s) do not trigger it many samples early when the SNR is high.
namespace canyon::radio {

/// One acquisition search of one array: what the receiver measured.
struct AcquisitionSearch {
  double start_rx_s = 0.0;       ///< lag 0 on the receiver's clock, s
  double sample_period_s = 0.0;  ///< lag spacing T_s, s
  int entries_per_lag = 0;       ///< K = M N_s^2 correlator outputs summed into each E[d]
  double noise_variance = 0.0;   ///< sigma_z^2 of one correlator output, W (known: k T B F / Q')
  std::vector<double> energy;    ///< E[d], d = 0..D-1, W
};

/// Energy threshold gamma for a false-alarm probability `false_alarm_probability` over a
/// signal-free window of `num_lags` lags. Throws std::invalid_argument on K < 1, noise <= 0,
/// num_lags < 1 or P_FA outside (0, 1).
double acquisitionThreshold(int entries_per_lag, double noise_variance, int num_lags,
                            double false_alarm_probability);

/// The detector's floor below the strongest lag, R dB (above: 25 dB keeps the pulse's tails
/// beyond 2 samples out and paths within the tracker's 20 dB in).
inline constexpr double kAcquisitionPeakRelativeDb = 25.0;

/// The detected first arrival's lag: the earliest lag above max(threshold, peak /
/// 10^(peak_relative_db / 10)) within `search_back_lags` (>= 0) before the strongest lag; -1
/// when no lag exceeds the threshold (a miss).
int detectFirstArrival(const AcquisitionSearch& search, double false_alarm_probability,
                       int search_back_lags, double peak_relative_db = kAcquisitionPeakRelativeDb);

/// The window start for a first arrival detected at `lag`: `guard_s` before it, rounded down to
/// a sample of the receiver's clock (as ReceiveWindow::following).
double windowStartFromDetection(const AcquisitionSearch& search, int lag, double guard_s);

}  // namespace canyon::radio
