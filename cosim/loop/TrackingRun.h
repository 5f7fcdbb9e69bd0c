#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "channel/PathSource.h"
#include "channel/bounds/StepBound.h"
#include "channel/raytrace/Scene.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/loop/ChannelErrors.h"
#include "cosim/loop/ChannelStage.h"
#include "cosim/loop/CrlbMetrics.h"
#include "cosim/loop/MisspecifiedMetrics.h"
#include "cosim/loop/OdometrySynthesizer.h"
#include "cosim/loop/ReceiverLoop.h"
#include "cosim/loop/ReceiverMetrics.h"
#include "cosim/receiver/Receiver.h"
#include "cosim/records/OutputFile.h"
#include "cosim/records/TrajectoryRecord.h"

// The channel and tracking part of a run, shared by `cosim run` (paths from the ray tracer) and
// `cosim import` (recorded paths): per step, true paths -> measurements of the receiver's beams
// -> tracker -> next beams; records (paths.csv, radio.csv, tracking.csv, records.h5) and the
// metrics of summary.json. Truth (the snapshot, the paths) is used here for records and metrics
// only. The receiver is any implementation of cosim/receiver/Receiver.h (ours by default);
// receivers "beside" it get the same measurements and are measured alike, their requests unused.
namespace canyon::cosim {

/// A receiver threw at a step: names it and the step. The records up to that step are kept
/// (the step's truth is recorded, its estimates are not).
class ReceiverFailure : public std::runtime_error {
 public:
  ReceiverFailure(const std::string& receiver, std::int64_t step, const std::string& what)
      : std::runtime_error("receiver '" + receiver + "' failed at step " + std::to_string(step) +
                           ": " + what),
        receiver_(receiver),
        step_(step) {}
  const std::string& receiver() const { return receiver_; }
  std::int64_t step() const { return step_; }

 private:
  std::string receiver_;
  std::int64_t step_;
};

/// The receivers of a run: `primary` chooses the beams (null: ours, ReceiverLoop, when
/// tracker.enabled); `beside` run on the same measurements for the side-by-side summary.
struct RunReceivers {
  std::unique_ptr<Receiver> primary;
  std::vector<std::unique_ptr<Receiver>> beside;
};

class TrackingRun {
 public:
  TrackingRun(const CosimConfig& config, std::unique_ptr<channel::PathSource> source,
              const radio::BsArray& bs, const channel::Scene* scene,
              const std::filesystem::path& record_dir, RunReceivers receivers = {});

  /// One step. Throws ReceiverFailure when a receiver throws.
  void step(const channel::TrafficSnapshot& snapshot);
  /// Adds channel, channel_error, position_error_m, track and the stage timings to `summary`
  /// (with receivers beside: "beside", their metrics by name),
  /// and writes records.h5 (the trajectory record, docs/dataset.md) with `end`, how the run
  /// ended (RunEnd as text).
  void finish(nlohmann::ordered_json* summary, const std::string& end = "completed");

  /// Truth and estimates of every step so far (what records.h5 holds).
  const TrajectoryRecord& record() const { return record_; }
  /// The step's measurements and true paths (after step()).
  const ChannelStage& channelStage() const { return channel_; }
  /// The primary receiver (null when the tracker is off).
  const Receiver* receiver() const { return receiver_.get(); }

 private:
  /// The truth half of a record step (pose, clock error, LOS flags, true paths).
  TrajectoryStep truthStep(const channel::TrafficSnapshot& snapshot) const;
  /// Adds the receiver's estimates of this step to `out`.
  void addEstimates(const ReceiverEstimates& e, const tracker::Odometry& odometry,
                    TrajectoryStep* out);
  /// `receiver`'s step, timed into `metrics`; throws ReceiverFailure.
  ReceiverEstimates stepReceiver(Receiver& receiver, const ReceiverStepInput& input,
                                 ReceiverMetrics* metrics);

  CosimConfig config_;
  radio::BsArray bs_;
  ChannelStage channel_;
  ChannelRecorder channel_recorder_;
  std::unique_ptr<Receiver> receiver_;
  std::optional<ReceiverMetrics> metrics_;  ///< of receiver_
  std::vector<std::unique_ptr<Receiver>> beside_;
  std::vector<ReceiverMetrics> beside_metrics_;
  std::filesystem::path record_dir_;
  TrajectoryRecord record_;
  OdometrySynthesizer odometry_;
  std::optional<bounds::StepBoundCalculator> crlb_;  ///< metrics.crlb with the tracker
  CrlbMetrics crlb_metrics_;
  std::optional<MisspecifiedMetrics> mcrb_;  ///< metrics.mcrb_every_steps > 0 with the tracker
  std::optional<OutputFile> tracking_;       ///< tracking.csv, when the tracker runs
  std::vector<ChannelStepStats> stats_;
  std::vector<double> best_snr_db_;
  // Acquisition searches (truth side: the detector's timing against the true paths).
  int acq_searches_ = 0, acq_misses_ = 0, acq_late_locks_ = 0, acq_early_locks_ = 0;
  std::vector<double> acq_timing_error_ns_;
  int steps_ = 0;
  double raytrace_ms_ = 0, radio_ms_ = 0;
};

}  // namespace canyon::cosim
