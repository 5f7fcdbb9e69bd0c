#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/radio/ArrayLayout.h"
#include "tracker/fmomp/ChannelEstimate.h"
#include "tracker/localization/LocalizationTypes.h"
#include "tracker/nets/ChatNets.h"

// The inputs of VO-ChAT and VP-ChAT (paper Sec. III-B, III-D) built from the last Gamma steps of
// the tracker's own estimates. The same code builds the training samples (`cosim train`, from
// recorded trajectories) and the inference inputs (ChatTracker), so the two cannot drift apart.
// No truth here: a training harness may put true headings / positions into the history entries
// (ChatStep::heading_rad, ChatStep::position_m), the tracker puts its own outputs there.
//
// Choices (docs/networks.md "Inputs"):
//  - One array's Z per step (N_est x 6): for all Gamma steps of a window the array selected (by
//    estimated power) at the window's LAST step. Rows beyond a step's Z, undetected rows and
//    non-finite rows are masked (ChannelWindow::valid = 0).
//  - VO-ChAT (Z-underbar: delay t on the receiver clock, offset carried; AoD local to the BS).
//    The AoA azimuth is first expressed in the VEHICLE frame, theta_v = local az + the array's
//    mounting yaw (radio::EgoArrayLayout, a static known fact), so one net serves the four
//    arrays. The column the net sees is then the heading the path implies if it were LOS,
//        delta = wrap(phi_az + BS boresight + pi - theta_v),
//    saturated as kImpliedHeadingScale_rad * tanh(delta / kImpliedHeadingScale_rad): an
//    invertible re-parametrisation of theta_v given the AoD column (nothing the paper's input
//    holds is removed), which puts the LOS paths' heading on one well-scaled column. Without it
//    the net had to learn the exact cancellation of two position-dependent angles spanning tens
//    of degrees to resolve headings that vary by 0.3 deg, and did not (docs/networks.md).
//  - VP-ChAT (Z, compensated, Sec. III-C end): AoA az global = theta_v + that step's heading
//    (the one its AoAs were compensated with), not wrapped; delay = t - that step's estimated
//    receiver clock error (absolute ToA, t-hat = t-underbar + t_off, t_off = -e). A step without
//    a clock estimate (no WLS fix) borrows the nearest later step's estimate in the window (the
//    nearest earlier one after the newest estimate; the clock drifts by < 1e-14 s per step). The
//    AoD stays local to the BS array (the global AoD differs by the constant BS boresight, which
//    the normalisation removes). The position sequence is relative to the current fix.
namespace canyon::tracker::nets {

/// Scale of the saturation of VO-ChAT's LOS-implied heading column, rad (0.5 deg: headings stay
/// within +-1.3 deg on the default road; NLOS paths' values saturate). Part of the trained
/// models' input contract: changing it invalidates them.
inline constexpr double kImpliedHeadingScale_rad = 0.5 * kPi / 180.0;

struct ChatInputsOptions {
  int history_length = 8;  ///< Gamma, steps per window, [2, 64]
  int num_paths = 5;       ///< N_est, rows of Z the nets take per step, [1, 64]
  /// The ego's roof arrays (mounting yaws for the vehicle-frame AoA), a static known fact.
  radio::EgoArrayLayout ego;
  /// The BS array (its boresight for the global AoD of VO-ChAT's LOS-implied heading).
  radio::BsArray bs;
  /// VP-ChAT's fix gate, m, > 0 (infinity: off): a fix farther than this from the
  /// constant-velocity extrapolation of the two previous position entries gives no position
  /// sequence (no VP-ChAT sample in training, no VP-ChAT output in the loop). Outlier fixes
  /// (WLS on a wrong path, 13 m at p95 on the default data) otherwise dominate the MSE and the
  /// correction's normalisation, and VP-ChAT learned neither them nor the sub-metre rest.
  double vp_fix_gate_m = 3.0;

  bool IsValid(std::string* why) const;
};

/// What the tracker knows about one step.
struct ChatStep {
  /// F-MOMP's Z per array (tracker::ZColumn; AoA local to the array, delay on the receiver
  /// clock). Any number of rows; rows beyond ChatInputsOptions::num_paths are an error.
  std::array<ZMatrix, radio::kNumEgoArrays> z;
  /// Per array and row of z: nonzero = a detected path. Shorter than z: missing rows undetected.
  std::array<std::vector<std::uint8_t>, radio::kNumEgoArrays> detected;
  int selected_array = -1;  ///< array used for localisation (largest estimated power), -1 none
  /// The step's heading, rad: VO-ChAT's output (or the caller's prior) at inference; the history
  /// input of later VO-ChAT windows and the compensation heading of VP-ChAT windows. NaN: unset.
  double heading_rad = std::numeric_limits<double>::quiet_NaN();
  std::optional<Eigen::Vector2d> fix_m;  ///< single-shot (WLS) fix of this step, if any
  /// WLS estimate of the receiver clock error e, s (true ToA = t - e). NaN: none.
  double clock_error_s = std::numeric_limits<double>::quiet_NaN();
  /// The step's entry of later position sequences, m: VP-ChAT's corrected position (or the fix
  /// before VP-ChAT runs) at inference.
  std::optional<Eigen::Vector2d> position_m;
};

/// The last Gamma steps and the window builders.
class ChatInputs {
 public:
  /// Asserts valid options.
  explicit ChatInputs(const ChatInputsOptions& options = {});

  const ChatInputsOptions& options() const { return options_; }
  int historyLength() const { return options_.history_length; }
  int numPaths() const { return options_.num_paths; }

  /// Appends a step (the oldest is dropped beyond Gamma). Throws std::invalid_argument when a Z
  /// has more rows than num_paths or the selected array is out of range.
  void push(ChatStep step);
  /// The newest step (push() must have been called).
  ChatStep& latest();
  const ChatStep& latest() const;
  /// Step i of the history, 0 = oldest.
  const ChatStep& at(int i) const { return steps_[static_cast<std::size_t>(i)]; }
  int size() const { return static_cast<int>(steps_.size()); }
  bool full() const { return size() == options_.history_length; }
  void clear() { steps_.clear(); }

  /// VO-ChAT's channel window (Z-underbar, AoA column = the saturated LOS-implied heading), or
  /// nullopt before Gamma steps, when the newest step has no selected array or that array has no
  /// valid path at that step.
  std::optional<ChannelWindow> orientationWindow() const;
  /// The Gamma - 1 headings before the newest step, oldest first; nullopt unless full and all
  /// finite.
  std::optional<Eigen::VectorXd> headingHistory() const;
  /// VP-ChAT's compensated channel window; nullopt as orientationWindow() and also when a step's
  /// heading is not finite or no step of the window has a clock estimate.
  std::optional<ChannelWindow> positionWindow() const;
  /// Gamma x 2, m: the position entries of the Gamma - 1 previous steps, then the newest step's
  /// fix, all RELATIVE TO that fix (the last row is 0); nullopt unless full, all those entries
  /// present, the newest fix present and inside the fix gate (vp_fix_gate_m). VP-ChAT's output is a
  /// correction of the fix, so the relative frame loses nothing, and the normalisation no longer
  /// has to resolve sub-metre corrections against a 200 m spread of absolute positions.
  std::optional<Eigen::MatrixXd> positionSequence() const;
  /// 2 r_{n-1} - r_{n-2} of the position entries of the two steps before the newest (r_{n-1}
  /// when only it exists); nullopt without one.
  std::optional<Eigen::Vector2d> extrapolatedPosition() const;
  /// The newest fix exists and lies outside the VP-ChAT fix gate (false without an
  /// extrapolation: nothing to compare with).
  bool fixOutsideGate() const;
  /// Forgets the position entries of every step but the newest (re-anchoring on the fixes).
  void clearPositionEntries();

 private:
  // Shared by both windows: z of `array` at every step, valid flags; az to the vehicle frame.
  std::optional<ChannelWindow> vehicleFrameWindow() const;

  ChatInputsOptions options_;
  std::deque<ChatStep> steps_;
};

/// The localisation paths of one array's stored Z (the detected rows with |alpha| > 0), equal to
/// localizationPathsFromEstimate() on the ArrayChannelEstimate the Z came from (Z is filled from
/// its paths). For replaying the WLS on recorded estimates.
std::vector<LocalizationPath> localizationPathsFromZ(const ZMatrix& z,
                                                     const std::vector<std::uint8_t>& detected,
                                                     int array);
/// All arrays of a step, appended in array order (as localizationPathsFromEstimates()).
std::vector<LocalizationPath> localizationPathsFromStep(const ChatStep& step);

/// A step's channels from F-MOMP's estimates (estimates[a] is array a): Z and detected flags.
/// The history fields stay unset.
ChatStep chatStepFromEstimates(const std::vector<ArrayChannelEstimate>& estimates,
                               int selected_array);

/// Appends a window to a Trainer dataset's arrays (n x Gamma x N_est x 6 floats and
/// n x Gamma x N_est flags, row-major).
void appendWindow(const ChannelWindow& window, std::vector<float>* channels,
                  std::vector<std::uint8_t>* path_valid);

}  // namespace canyon::tracker::nets
