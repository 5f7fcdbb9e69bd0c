#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cosim/config/CosimConfig.h"
#include "cosim/records/TrajectoryRecord.h"
#include "tracker/localization/LocalizationTypes.h"
#include "tracker/nets/ChatInputs.h"
#include "tracker/nets/ChatTracker.h"
#include "tracker/nets/TrainingSamples.h"
#include "tracker/pipeline/ReceiverPipeline.h"

// The receiver pipeline run again on what records.h5 stored: F-MOMP's Z and detected rows per
// array, the selected array, the time and the odometry of every step. The pipeline is the one the
// loop ran (tracker::ReceiverPipeline), so a replay with the run's configuration reproduces the
// run's estimates, and the training replay (cosim train) sees exactly the loop's fixes.
namespace canyon::cosim {

/// The effective configuration a record stores (TrajectoryRecord::config_ini), read through the
/// schema; the defaults when it has none (and then no plausible region: "none"). The scenario
/// files it names need not exist here,
/// except for a record older than tracker.plausible_region_m: its "auto" region is read from
/// them (cosim/config/PlausibleRegion.h), a ConfigError naming the file when they are gone.
CosimConfig configOfRecord(const TrajectoryRecord& record);
/// BS array and ego layout of a record (configOfRecord()).
tracker::LocalizationGeometry geometryOfRecord(const TrajectoryRecord& record);

/// The receiver's channels of a recorded step (Z per array, detected flags, selected array);
/// the history fields stay unset.
tracker::nets::ChatStep chatStepFromRecord(const TrajectoryStep& step);

/// The pipeline's input at a recorded step: its channels, time and odometry (with the
/// data-sheet sigma of `config`, as OdometrySynthesizer gives it) and `orientation`.
tracker::ReceiverInput receiverInputOf(const TrajectoryStep& step, const CosimConfig& config,
                                       const tracker::OrientationInput& orientation);

/// The OrientationInput of tracker.orientation at a step whose true heading is
/// `true_heading_rad` (read only in the evaluation mode true_for_evaluation).
tracker::OrientationInput orientationInputFor(const std::string& mode, double true_heading_rad);

/// One step of a replay of the receiver pipeline on recorded Z, and the step's entry of later
/// position sequences ChatTracker recorded (VP-ChAT's output, the fix, or the extrapolation
/// without a fix).
struct ReplayStep : tracker::ReceiverOutput {
  std::optional<Eigen::Vector2d> position_entry;
};

/// Replays one trajectory through tracker::ReceiverPipeline with `chat` (reset first), the chain
/// the loop runs, without the UKF and with tracker.orientation = estimated: VO-ChAT (prior:
/// `prior_heading_rad`, the road direction, before its first output) -> WLS with its heading ->
/// EKF -> VP-ChAT. No truth is read.
std::vector<ReplayStep> replayTrajectory(const TrajectoryRecord& record,
                                         tracker::nets::ChatTracker& chat,
                                         double prior_heading_rad);

/// A record as the training samples' input (tracker/nets/TrainingSamples.h): channels and truth
/// per step, group = record.index; with `replay` (replayTrajectory() of the same record) the
/// history fields the loop recorded: VO-ChAT's heading, the fix and clock error of `fix` (the
/// WLS's or the fused pose's) when there was one, and the position entry.
tracker::nets::LabelledTrajectory labelledTrajectory(
    const TrajectoryRecord& record, const std::vector<ReplayStep>* replay = nullptr,
    tracker::nets::VpChatFix fix = tracker::nets::VpChatFix::kWls);
/// labelledTrajectory() of each record; `replays` (optional) in the same order.
std::vector<tracker::nets::LabelledTrajectory> labelledTrajectories(
    const std::vector<TrajectoryRecord>& records,
    const std::vector<std::vector<ReplayStep>>* replays = nullptr,
    tracker::nets::VpChatFix fix = tracker::nets::VpChatFix::kWls);

/// The run's tracking.csv, computed again from `record` (a run's records.h5) with the run's own
/// configuration and model files: the pipeline, the nets, the orientation mode, the UKF. Equal
/// to the run's file byte for byte when the pipeline and the models are unchanged.
std::string replayTrackingCsv(const TrajectoryRecord& record);

}  // namespace canyon::cosim
