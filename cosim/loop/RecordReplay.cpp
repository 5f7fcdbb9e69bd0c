#include "cosim/loop/RecordReplay.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "cosim/config/ConfigSchema.h"
#include "cosim/config/PlausibleRegion.h"
#include "cosim/loop/ReceiverLoop.h"
#include "cosim/records/TrackingCsv.h"

namespace canyon::cosim {
namespace fs = std::filesystem;

CosimConfig configOfRecord(const TrajectoryRecord& record) {
  CosimConfig config;
  if (record.config_ini.empty()) {
    config.tracker.plausible_region_m = "none";  // no configuration, no map: no gate
    return config;
  }
  ConfigSchema schema = makeConfigSchema(&config);
  const fs::path tmp =
      fs::temp_directory_path() / ("canyon_record_config_" + std::to_string(::getpid()) + ".ini");
  {
    std::ofstream f(tmp);
    f << record.config_ini;
    if (!f.flush()) throw std::runtime_error(tmp.string() + ": cannot write the record's config");
  }
  try {
    schema.load(tmp.string(), {});
  } catch (...) {
    fs::remove(tmp);
    throw;
  }
  fs::remove(tmp);
  return config;
}

tracker::LocalizationGeometry geometryOfRecord(const TrajectoryRecord& record) {
  const CosimConfig config = configOfRecord(record);
  return tracker::LocalizationGeometry{config.bs, config.ego_arrays};
}

tracker::nets::ChatStep chatStepFromRecord(const TrajectoryStep& step) {
  tracker::nets::ChatStep s;
  s.z = step.z;
  s.detected = step.z_detected;
  s.selected_array = step.selected_array;
  return s;
}

tracker::ReceiverInput receiverInputOf(const TrajectoryStep& step, const CosimConfig& config,
                                       const tracker::OrientationInput& orientation) {
  tracker::ReceiverInput in;
  in.time_s = step.time_s;
  in.channels = chatStepFromRecord(step);
  in.orientation = orientation;
  // records.h5 stores a missing odometry value as NaN.
  if (std::isfinite(step.odometry_speed_mps)) {
    in.odometry.speed_mps = step.odometry_speed_mps;
    in.odometry.speed_sd_mps = std::max(config.odometry.speed_sd_mps, 1e-3);
  }
  if (std::isfinite(step.odometry_yaw_rate_rps))
    in.odometry.yaw_rate_radps = step.odometry_yaw_rate_rps;
  return in;
}

tracker::OrientationInput orientationInputFor(const std::string& mode, double true_heading_rad) {
  if (mode == "true_for_evaluation")
    return tracker::OrientationInput::trueOrientationForEvaluation(true_heading_rad);
  if (mode == "none") return tracker::OrientationInput::none();
  // "estimated": no value from here; the pipeline compensates with VO-ChAT's heading.
  return tracker::OrientationInput{};
}

std::vector<ReplayStep> replayTrajectory(const TrajectoryRecord& record,
                                         tracker::nets::ChatTracker& chat,
                                         double prior_heading_rad) {
  const CosimConfig config = configOfRecord(record);
  tracker::ReceiverPipelineOptions options;
  options.road_direction_rad = prior_heading_rad;
  options.plausible_region = plausibleRegionOf(config);
  options.ukf = false;  // evaluate-nets reads the dataset run's UKF
  tracker::ReceiverPipeline pipeline(tracker::LocalizationGeometry{config.bs, config.ego_arrays},
                                     options, &chat);
  std::vector<ReplayStep> out;
  out.reserve(record.steps.size());
  for (const TrajectoryStep& s : record.steps) {
    ReplayStep r;
    static_cast<tracker::ReceiverOutput&>(r) =
        pipeline.step(receiverInputOf(s, config, tracker::OrientationInput{}));
    r.position_entry = chat.inputs().latest().position_m;
    out.push_back(r);
  }
  return out;
}

tracker::nets::LabelledTrajectory labelledTrajectory(const TrajectoryRecord& record,
                                                     const std::vector<ReplayStep>* replay,
                                                     tracker::nets::VpChatFix fix) {
  if (replay && replay->size() != record.steps.size())
    throw std::invalid_argument("labelledTrajectory: the replay is not of this record");
  tracker::nets::LabelledTrajectory t;
  t.group = record.index;
  t.steps.reserve(record.steps.size());
  for (std::size_t i = 0; i < record.steps.size(); ++i) {
    const TrajectoryStep& s = record.steps[i];
    tracker::nets::LabelledStep l;
    l.channels = chatStepFromRecord(s);
    l.true_heading_rad = s.true_heading_rad;
    l.true_xy_m = s.true_xy_m;
    if (replay) {
      const ReplayStep& r = (*replay)[i];
      l.channels.heading_rad = r.vochat_heading_rad;
      if (const std::optional<tracker::VpChatInput> f = tracker::vpChatInputOf(r, fix)) {
        l.channels.fix_m = f->position_m;
        l.channels.clock_error_s = f->clock_error_s;
      }
      l.channels.position_m = r.position_entry;
    }
    t.steps.push_back(std::move(l));
  }
  return t;
}

std::vector<tracker::nets::LabelledTrajectory> labelledTrajectories(
    const std::vector<TrajectoryRecord>& records,
    const std::vector<std::vector<ReplayStep>>* replays, tracker::nets::VpChatFix fix) {
  std::vector<tracker::nets::LabelledTrajectory> out;
  out.reserve(records.size());
  for (std::size_t k = 0; k < records.size(); ++k)
    out.push_back(labelledTrajectory(records[k], replays ? &(*replays)[k] : nullptr, fix));
  return out;
}

std::string replayTrackingCsv(const TrajectoryRecord& record) {
  const CosimConfig config = configOfRecord(record);
  std::optional<tracker::nets::ChatTracker> chat = loadChatTracker(config, config.bs);
  tracker::ReceiverPipeline pipeline(tracker::LocalizationGeometry{config.bs, config.ego_arrays},
                                     receiverPipelineOptions(config), chat ? &*chat : nullptr);
  std::string csv = trackingCsvHeader(config.metrics.crlb, config.tracker.fused, record.mcrb);
  for (const TrajectoryStep& s : record.steps) {
    const tracker::OrientationInput orientation =
        orientationInputFor(config.tracker.orientation, s.true_heading_rad);
    const tracker::ReceiverOutput& r = pipeline.step(receiverInputOf(s, config, orientation));
    csv += trackingCsvRow(s.step, r, s.true_xy_m, s.true_clock_error_s,
                          config.metrics.crlb ? &s.crlb : nullptr, config.tracker.fused,
                          record.mcrb ? &s.mcrb : nullptr);
  }
  return csv;
}

}  // namespace canyon::cosim
