#include "tracker/nets/TrainingSamples.h"

#include <optional>
#include <utility>

namespace canyon::tracker::nets {

OrientationDataset orientationSamples(const std::vector<LabelledTrajectory>& trajectories,
                                      const ChatInputsOptions& options, HistorySource history) {
  OrientationDataset d;
  d.history_length = options.history_length;
  d.num_paths = options.num_paths;
  for (const LabelledTrajectory& t : trajectories) {
    ChatInputs in(options);
    for (const LabelledStep& s : t.steps) {
      ChatStep step = s.channels;
      if (history == HistorySource::kTruth) step.heading_rad = s.true_heading_rad;
      in.push(std::move(step));
      const std::optional<ChannelWindow> w = in.orientationWindow();
      const std::optional<Eigen::VectorXd> h = in.headingHistory();
      if (!w || !h) continue;
      appendWindow(*w, &d.channels, &d.path_valid);
      for (Eigen::Index j = 0; j < h->size(); ++j)
        d.heading_history_rad.push_back(static_cast<float>((*h)[j]));
      d.heading_rad.push_back(static_cast<float>(s.true_heading_rad));
      d.group.push_back(t.group);
    }
  }
  return d;
}

PositionDataset positionSamples(const std::vector<LabelledTrajectory>& trajectories,
                                const ChatInputsOptions& options, HistorySource history) {
  PositionDataset d;
  d.history_length = options.history_length;
  d.num_paths = options.num_paths;
  for (const LabelledTrajectory& t : trajectories) {
    ChatInputs in(options);
    for (const LabelledStep& s : t.steps) {
      ChatStep step = s.channels;
      if (history == HistorySource::kTruth) step.position_m = s.true_xy_m;
      const std::optional<Eigen::Vector2d> fix = step.fix_m;
      in.push(std::move(step));
      if (!fix) continue;
      // A fix farther from the truth than the fix gate is no sample: with true entries the gate
      // in positionSequence() leaves such fixes out already; with own-history entries a lost
      // track can agree with a wrong fix, and its tens-of-metres target would dominate the MSE.
      if ((s.true_xy_m - *fix).norm() > options.vp_fix_gate_m) continue;
      const std::optional<ChannelWindow> w = in.positionWindow();
      const std::optional<Eigen::MatrixXd> seq = in.positionSequence();
      if (!w || !seq) continue;
      appendWindow(*w, &d.channels, &d.path_valid);
      for (Eigen::Index r = 0; r < seq->rows(); ++r) {
        d.positions_m.push_back(static_cast<float>((*seq)(r, 0)));
        d.positions_m.push_back(static_cast<float>((*seq)(r, 1)));
      }
      const Eigen::Vector2d correction = s.true_xy_m - *fix;
      d.correction_m.push_back(static_cast<float>(correction.x()));
      d.correction_m.push_back(static_cast<float>(correction.y()));
      d.group.push_back(t.group);
    }
  }
  return d;
}

}  // namespace canyon::tracker::nets
