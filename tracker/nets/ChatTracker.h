#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/radio/ArrayLayout.h"
#include "tracker/fmomp/ChannelEstimate.h"
#include "tracker/localization/LocalizationTypes.h"
#include "tracker/nets/ChatInputs.h"
#include "tracker/nets/ChatNets.h"

// VO-ChAT and VP-ChAT in the tracking loop (paper Fig. 3): per step
//   1. beginStep(F-MOMP estimates of the 4 arrays, selected array)
//   2. predictHeading(prior)   -> VO-ChAT's heading (nullopt before Gamma steps of history)
//      the caller compensates the AoAs with it (or with its prior) and runs the WLS;
//   3. correctPosition(fix, clock error) -> VP-ChAT's corrected position (nullopt before
//      Gamma steps, or without a fix).
// Its inputs are the tracker's estimates, static known facts (array layout) and the trained
// models; its API takes no truth. The histories the nets read are their own earlier outputs
// (docs/networks.md "In the loop"):
//  - heading history: VO-ChAT's outputs; a step where VO-ChAT did not run (the first Gamma - 1
//    steps, no selected array, no model) records the caller's prior;
//  - position sequence: VP-ChAT's corrected positions; a step where VP-ChAT did not run records
//    the single-shot fix; a step without a fix records the constant-velocity extrapolation of
//    the two previous entries (the previous entry when only one exists, nothing when none), and
//    VP-ChAT does not run at a step without a fix (the caller keeps its EKF / UKF estimate).
//    A fix outside the fix gate (ChatInputsOptions::vp_fix_gate_m from that extrapolation) is
//    treated as missing, up to kGateLockoutSteps times in a row. VP-ChAT correcting the fix by
//    more than kDivergedCorrection_m on kGateLockoutSteps steps in a row has left the
//    measurements: the position history is then rebuilt from the fixes.
namespace canyon::tracker::nets {

class ChatTracker {
 public:
  /// Consecutive fixes outside the fix gate after which the position history is dropped and
  /// rebuilt from the fixes (a lost track must not reject good fixes forever).
  static constexpr int kGateLockoutSteps = 20;
  /// A correction larger than this, m, on kGateLockoutSteps steps in a row is a diverged
  /// history, not a correction: VP-ChAT's own past outputs (its history input) can lock onto an
  /// offset from the truth that the fixes, inside the fix gate, no longer pull back (seen on 4
  /// of 40 held-out trajectories: 1.9 m for the whole run, the fused fixes 0.1 m off). 1 m is
  /// above the fused pose's p95 error in our world (0.73 m on the train trajectories) and twice
  /// the paper's VP-ChAT p95 (0.43 m).
  static constexpr double kDivergedCorrection_m = 1.0;

  /// Either net may be absent (the tracker then only keeps the history). When both are given
  /// they must agree on Gamma and N_est (std::invalid_argument otherwise).
  ChatTracker(std::optional<OrientationNet> vochat, std::optional<PositionNet> vpchat,
              const LocalizationGeometry& geometry);
  /// Loads the model files; an empty path leaves that net out. Throws std::runtime_error naming
  /// the file (missing, corrupt, wrong kind: a VP-ChAT file given as VO-ChAT and vice versa).
  static ChatTracker fromFiles(const std::string& vochat_model, const std::string& vpchat_model,
                               const LocalizationGeometry& geometry);

  bool hasOrientationNet() const { return vochat_.has_value(); }
  bool hasPositionNet() const { return vpchat_.has_value(); }
  /// The single-shot estimate VP-ChAT corrects (its model's contract); kWls without VP-ChAT.
  VpChatFix positionFix() const { return vpchat_ ? vpchat_->options().fix : VpChatFix::kWls; }
  int historyLength() const { return inputs_.historyLength(); }  ///< Gamma
  int numPaths() const { return inputs_.numPaths(); }            ///< N_est the nets take

  /// Starts a step with F-MOMP's output (estimates[a] = array a) and the array selected for
  /// localisation (-1: none). Throws std::invalid_argument when an estimate has more than
  /// numPaths() rows.
  void beginStep(const std::vector<ArrayChannelEstimate>& estimates, int selected_array);
  /// Same from stored channels (replay of recorded estimates); the history fields of `step` are
  /// overwritten by the next two calls.
  void beginStep(ChatStep step);

  /// VO-ChAT's heading at this step, rad, or nullopt (no model, fewer than Gamma steps, no
  /// selected array, a non-finite history entry). The step's history entry is the returned
  /// heading, else `prior_heading_rad`, which the caller should also compensate with: before
  /// VO-ChAT's first output a known map fact (the road direction) or a filter's heading, later
  /// the previous step's heading (lastHeading()). Never the truth.
  std::optional<double> predictHeading(double prior_heading_rad);
  /// The heading recorded for the current step by predictHeading() (NaN before).
  double currentHeading() const;
  /// The newest recorded heading of an earlier or the current step (nullopt when none).
  std::optional<double> lastHeading() const;

  /// VP-ChAT's corrected position at this step, m, or nullopt (no model, fewer than Gamma
  /// steps, no fix, no selected array, a missing history entry). `fix_m`: the single-shot
  /// estimate of positionFix() (the WLS fix computed with the heading of predictHeading(), or
  /// the fused pose); `clock_error_s`: its receiver clock error estimate, ignored without a fix.
  std::optional<Eigen::Vector2d> correctPosition(const std::optional<Eigen::Vector2d>& fix_m,
                                                 double clock_error_s);

  /// Forgets the history (a new trajectory).
  void reset() {
    inputs_.clear();
    gated_streak_ = 0;
    diverged_streak_ = 0;
  }
  /// The history the nets read (tests, diagnostics).
  const ChatInputs& inputs() const { return inputs_; }
  const OrientationNet* orientationNet() const { return vochat_ ? &*vochat_ : nullptr; }
  const PositionNet* positionNet() const { return vpchat_ ? &*vpchat_ : nullptr; }

 private:
  std::optional<OrientationNet> vochat_;
  std::optional<PositionNet> vpchat_;
  ChatInputs inputs_;
  int gated_streak_ = 0;        // consecutive fixes outside the fix gate
  int diverged_streak_ = 0;     // consecutive corrections above kDivergedCorrection_m
  bool heading_done_ = false;   // predictHeading() was called for the current step
  bool position_done_ = false;  // correctPosition() was called for the current step
};

/// Sets LibTorch's intra-op thread count for the process (the nets never change it themselves);
/// 1 in the loop: the per-step budget is for one core, and results do not depend on it.
void setNetThreads(int threads);
/// LibTorch's current intra-op thread count.
int netThreads();

}  // namespace canyon::tracker::nets
