#pragma once

#include <vector>

#include <Eigen/Core>

#include "tracker/nets/ChatInputs.h"
#include "tracker/nets/Trainer.h"

// The training samples of VO-ChAT and VP-ChAT (paper Sec. IV: 24 train trajectories), built by
// the same ChatInputs windows the nets read in the loop, with the truth as targets. A sample
// generator sees the truth by definition; the nets' inference path (ChatTracker) never does.
namespace canyon::tracker::nets {

/// One recorded step: F-MOMP's output and, after a replay of the receiver pipeline, the history
/// fields the loop recorded (heading, fix, clock error, position entry); plus the truth.
struct LabelledStep {
  ChatStep channels;
  double true_heading_rad = 0.0;
  Eigen::Vector2d true_xy_m = Eigen::Vector2d::Zero();
};

struct LabelledTrajectory {
  int group = 0;  ///< the trajectory's number (Dataset::group: the validation split's unit)
  std::vector<LabelledStep> steps;
};

/// Where the history entries of a window come from.
enum class HistorySource {
  kTruth,  ///< the true headings / positions (the Trainer perturbs them): round 1
  kOwn,    ///< the replay's own outputs, as in the loop: the fine-tuning rounds
};

/// VO-ChAT samples: one per step with a full window; target the true heading. With kOwn the
/// history entries are channels.heading_rad (VO-ChAT's output of the replay, or its prior).
OrientationDataset orientationSamples(const std::vector<LabelledTrajectory>& trajectories,
                                      const ChatInputsOptions& options, HistorySource history);

/// VP-ChAT samples of replayed trajectories (channels.heading_rad the compensation heading,
/// channels.fix_m and clock_error_s the WLS's): one per step with a fix and a full window;
/// target true position - fix. No sample without a fix or with a fix farther than
/// ChatInputsOptions::vp_fix_gate_m from the truth. With kOwn the history entries are
/// channels.position_m (VP-ChAT's output of the replay, the fix, or the extrapolation).
PositionDataset positionSamples(const std::vector<LabelledTrajectory>& trajectories,
                                const ChatInputsOptions& options, HistorySource history);

}  // namespace canyon::tracker::nets
