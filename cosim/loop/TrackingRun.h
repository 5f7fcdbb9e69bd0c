#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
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
#include "cosim/loop/OdometrySynthesizer.h"
#include "cosim/loop/ReceiverLoop.h"
#include "cosim/records/OutputFile.h"
#include "cosim/records/TrajectoryRecord.h"

// The channel and tracking part of a run, shared by `cosim run` (paths from the ray tracer) and
// `cosim import` (recorded paths): per step, true paths -> measurements of the receiver's beams
// -> tracker -> next beams; records (paths.csv, radio.csv, tracking.csv, records.h5) and the
// metrics of summary.json. Truth (the snapshot, the paths) is used here for records and metrics
// only.
namespace canyon::cosim {

class TrackingRun {
 public:
  TrackingRun(const CosimConfig& config, std::unique_ptr<channel::PathSource> source,
              const radio::BsArray& bs, const channel::Scene* scene,
              const std::filesystem::path& record_dir);

  void step(const channel::TrafficSnapshot& snapshot);
  /// Adds channel, channel_error, position_error_m, track and the stage timings to `summary`,
  /// and writes records.h5 (the trajectory record, docs/dataset.md) with `end`, how the run
  /// ended (RunEnd as text).
  void finish(nlohmann::ordered_json* summary, const std::string& end = "completed");

  /// Truth and estimates of every step so far (what records.h5 holds).
  const TrajectoryRecord& record() const { return record_; }

 private:
  /// The truth half of a record step (pose, clock error, LOS flags, true paths).
  TrajectoryStep truthStep(const channel::TrafficSnapshot& snapshot) const;
  /// Adds the receiver's estimates of this step to `out`.
  void addEstimates(const tracker::ReceiverOutput& r, const tracker::Odometry& odometry,
                    TrajectoryStep* out);

  CosimConfig config_;
  radio::BsArray bs_;
  ChannelStage channel_;
  ChannelRecorder channel_recorder_;
  std::unique_ptr<ReceiverLoop> receiver_;
  std::filesystem::path record_dir_;
  TrajectoryRecord record_;
  OdometrySynthesizer odometry_;
  ChannelErrors channel_errors_;
  std::optional<bounds::StepBoundCalculator> crlb_;  ///< metrics.crlb with the tracker
  CrlbMetrics crlb_metrics_;
  std::optional<OutputFile> tracking_;  ///< tracking.csv, when the tracker runs
  std::vector<ChannelStepStats> stats_;
  std::vector<double> best_snr_db_;
  // Acquisition searches (truth side: the detector's timing against the true paths).
  int acq_searches_ = 0, acq_misses_ = 0, acq_late_locks_ = 0, acq_early_locks_ = 0;
  std::vector<double> acq_timing_error_ns_;
  std::vector<double> wls_error_m_, ekf_error_m_, ukf_error_m_, vpchat_error_m_, fused_error_m_;
  std::vector<double> fused_heading_error_deg_;  ///< fused estimate, deg
  std::vector<double> vochat_error_deg_;
  std::vector<double> road_heading_error_deg_, ekf_heading_error_deg_;  ///< baselines
  int steps_ = 0, no_fix_steps_ = 0;
  std::array<int, radio::kNumEgoArrays> fmomp_detected_steps_{};  ///< steps with a detected path
  double raytrace_ms_ = 0, radio_ms_ = 0, fmomp_ms_ = 0, localization_ms_ = 0, nets_ms_ = 0;
};

}  // namespace canyon::cosim
