#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/radio/AcquisitionDetector.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/Pilots.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/RaisedCosinePulse.h"
#include "channel/radio/ReceiveWindow.h"
#include "channel/synthesis/ClockOffset.h"
#include "channel/synthesis/MeasurementDiagnostics.h"

// The truth side of the radio: turns the true paths of a step into the measurements a hybrid
// MIMO receiver would collect with the beams the tracker asked for (eqs. chan_mod, receive_sig,
// receive_mat). The tracker must not include this header (it sees Measurements only).
//
// Per path l (global angles converted to local: AoA by heading + array yaw, AoD by the BS
// boresight; delay in the window tau_l = t_l - t_off):
//   y_m[q] = sum_l sqrt(P_t) alpha_l (W_m^H a_r,l) (a_t,l^H F_m) sum_d f_p(d T_s - tau_l) s[q - d]
//            + W_m^H n_m[q],
// then whitened by L_m^{-1}. Computed in the path domain (per path and pair m: two N_s-vectors
// of beam responses and the pulse-delayed pilot sums), never forming the N_r x N_t x N_d taps.
//
// Noise: n_m[q] ~ CN(0, sigma^2 I_{N_r}) per antenna element (thermal noise k T B F of each
// element's chain), so W_m^H n_m[q] ~ CN(0, sigma^2 W_m^H W_m) and the whitened noise
// L_m^{-1} W_m^H n_m[q] ~ CN(0, sigma^2 I_{N_s}). The paper writes CN(0, sigma^2 / N_r I) and
// then sigma^2 I after whitening; the two cannot both hold, and the second (the one F-MOMP's
// whitening relies on) is kept. The path-domain synthesizer draws the whitened noise directly
// (identical in distribution, N_s instead of N_r draws per sample); the tap-domain reference
// draws per-antenna noise and whitens it.
//
// Randomness: the noise of (step, array) comes from std::mt19937_64(noiseSeed(seed, step,
// array)); results do not depend on thread count.
namespace canyon::radio {

/// Truth about the step that the synthesizer needs besides the paths.
struct SynthesisStep {
  std::int64_t step = 0;
  double time_s = 0.0;       ///< true time, s (drives the clock drift)
  double heading_rad = 0.0;  ///< true vehicle heading, counter-clockwise from +x
};

class MeasurementSynthesizer {
 public:
  /// `options` must be valid (RadioOptions::IsValid).
  explicit MeasurementSynthesizer(const RadioOptions& options, const BsArray& bs = {},
                                  const EgoArrayLayout& layout = {});

  const RadioOptions& options() const { return options_; }
  const Pilots& pilots() const { return pilots_; }
  const RaisedCosinePulse& pulse() const { return pulse_; }
  const ClockOffset& clock() const { return clock_; }
  void setClock(const ClockOffset& clock) { clock_ = clock; }
  const BsArray& bs() const { return bs_; }
  const EgoArrayLayout& layout() const { return layout_; }

  /// Measurements of the four arrays; arrays whose plan is empty get M = 0. OpenMP across the
  /// arrays on `num_threads` (>= 1) threads; the result does not depend on it. Returns false (and
  /// leaves `out` unspecified) when a non-empty plan does not match the options and arrays (N_s,
  /// N_t, N_r).
  bool synthesize(const channel::PathSet& paths, const std::array<BeamPlan, kNumEgoArrays>& plans,
                  const std::array<ReceiveWindow, kNumEgoArrays>& windows,
                  const SynthesisStep& step, Measurements* out,
                  MeasurementDiagnostics* diagnostics = nullptr, int num_threads = 1);

  /// One array, path domain. Not re-entrant for the same `array` (one workspace per array);
  /// different arrays may run concurrently.
  bool synthesizeArray(int array, const std::vector<channel::Path>& paths, const BeamPlan& plan,
                       const ReceiveWindow& window, const SynthesisStep& step,
                       ArrayMeasurements* out, ArrayDiagnostics* diagnostics = nullptr);

  /// Reference implementation for tests: builds the taps H_d of eq. (chan_mod) explicitly and
  /// applies eq. (receive_mat) literally, with per-antenna noise n_m[q] ~ CN(0, sigma^2 I_{N_r})
  /// whitened by L_m^{-1} W_m^H (another draw than the path domain's). Slow (N_r N_t N_d).
  bool synthesizeTapDomain(int array, const std::vector<channel::Path>& paths, const BeamPlan& plan,
                           const ReceiveWindow& window, const SynthesisStep& step,
                           ArrayMeasurements* out, ArrayDiagnostics* diagnostics = nullptr) const;

  /// Where the window of `array` starts on the receiver's clock for this request: the
  /// requested start, or at acquisition with AcquisitionTiming::kTrueForEvaluation
  /// Ts floor((t_first + clock_error - guard) / Ts) (0 when there is no path). With
  /// kDetected (the default) synthesizeArray places an acquisition window from the detector on
  /// the acquisition search instead (AcquisitionDetector.h), never from the paths.
  double windowStart_rx_s(const std::vector<channel::Path>& paths, const ReceiveWindow& window,
                          double clock_error_s) const;

 private:
  /// Scratch buffers of one array, grown to the largest size seen and viewed through Maps of
  /// the current shape, so that steady-state steps do not allocate.
  struct Workspace {
    Eigen::MatrixXcd rx_h, rx_v;      ///< per path 1-D receive steering factors
    Eigen::MatrixXcd tx_h, tx_v;      ///< per path 1-D transmit steering factors
    Eigen::MatrixXcd coef;            ///< L: sqrt(P_t) alpha_l
    Eigen::MatrixXcd delayed;         ///< N_s x (L Q): pulse-delayed pilot sums per path
    Eigen::MatrixXcd resp_h, resp_v;  ///< (M N_s) x L: 1-D beam responses
    Eigen::MatrixXcd rx_resp;         ///< (M N_s) x L: L_m^{-1} W_m^H a_r sqrt(P_t) alpha
    Eigen::MatrixXcd tx_resp;         ///< (M N_s) x L: a_t^H F
    Eigen::MatrixXcd rows;            ///< Q x (M L): column m L + l = ((a_t^H F_m) Z_l)^T
    Eigen::MatrixXcd gram, gram_v;    ///< N_s x N_s
    Eigen::MatrixXcd identity;        ///< N_s x N_s
    Eigen::VectorXd taps;             ///< N_d
    AcquisitionSearch search;         ///< the last acquisition search
    Eigen::MatrixXcd search_gram;     ///< L x L: G of searchEnergy
    std::vector<double> search_tau, search_pulse;
    std::vector<int> search_active;
  };
  /// Paths at least this fraction of the strongest path's power (20 dB) count for the
  /// acquisition's timing error and late locks (diagnostics only).
  static constexpr double kSignificantPathFraction = 0.01;

  /// The acquisition search's energy per lag (AcquisitionDetector.h) from the true paths, the
  /// beam responses in `ws` (rx_resp, tx_resp of this plan) and the search noise.
  void searchEnergy(const std::vector<channel::Path>& paths, int num_pairs, int ns,
                    double clock_error_s, double search_start_rx_s, const SynthesisStep& step,
                    int array, Workspace* ws, AcquisitionSearch* search) const;
  /// Lag 0 of an acquisition search in `window` on the receiver's clock: the receiver's choice
  /// (ReceiveWindow::search_start_rx_s), else RadioOptions::acquisition_search_start_s.
  double searchStart_rx_s(const ReceiveWindow& window) const;
  void fillAcquisitionDiagnostics(const std::vector<channel::Path>& paths,
                                  const AcquisitionSearch& search, int lag, double clock_error_s,
                                  ArrayDiagnostics* d) const;

  bool planMatches(const BeamPlan& plan) const;
  /// Whitened combiners of `plan` into out->combiners_whitened and L_m^{-1} into
  /// out->whitening; returns the number of regularised pairs.
  int whitenCombiners(const BeamPlan& plan, Workspace* ws, ArrayMeasurements* out) const;
  void fillDiagnostics(const std::vector<channel::Path>& paths, double window_offset_s,
                       double signal_energy, int regularised, const ArrayMeasurements& out,
                       ArrayDiagnostics* diagnostics) const;

  RadioOptions options_;
  BsArray bs_;
  EgoArrayLayout layout_;
  Pilots pilots_;
  Eigen::MatrixXcd delayed_pilots_;
  RaisedCosinePulse pulse_;
  ClockOffset clock_;
  double sqrt_tx_power_ = 0.0;
  double noise_variance_w_ = 0.0;
  std::array<Workspace, kNumEgoArrays> workspaces_;
};

}  // namespace canyon::radio
