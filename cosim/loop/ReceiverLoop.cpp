#include "cosim/loop/ReceiverLoop.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "cosim/config/PlausibleRegion.h"
#include "cosim/loop/RoadPriorOfConfig.h"
#include "cosim/loop/ThreadCount.h"
#include "tracker/common/Stopwatch.h"

namespace canyon::cosim {

tracker::ChannelTrackerOptions channelTrackerOptions(const CosimConfig& config) {
  tracker::ChannelTrackerOptions o;
  // The ego elements' pattern is a hardware fact the receiver knows: elements mounted on the
  // body (3gpp38901_on_body) receive nothing from behind, so there are no back-lobe images to
  // mirror, and a mirrored path could only be a front path turned round.
  o.back_lobe.enabled = config.tracker.back_lobe_resolution &&
                        config.raytrace.ego_pattern != channel::ElementPattern::k3gpp38901OnBody;
  // The BS sector is the scenario's: F-MOMP's acquisition grids and re-acquisition beams.
  o.array.fmomp.sector = config.bs_sector.beamOptions();
  o.array.away_search_interval_steps = config.tracker.away_search_interval_steps;
  o.reacquire_at_last_timing = config.tracker.reacquire_at_last_timing;
  o.reacquisition_search_back_s = config.tracker.reacquisition_search_back_s;
  o.num_threads = resolveThreadCount(config.run.threads);
  return o;
}

tracker::ReceiverPipelineOptions receiverPipelineOptions(const CosimConfig& config) {
  tracker::ReceiverPipelineOptions o;
  // The map's road direction, read at the receiver's own estimates (RoadPrior.h).
  const RoadPriorOfConfig road = roadPriorOf(config);
  o.road_heading_at = road.heading_at;
  o.road_start_m = road.route_start_m;
  o.plausible_region = plausibleRegionOf(config);
  o.ukf = config.tracker.ukf;
  o.fused = config.tracker.fused;
  // The receiver knows its sensors' data-sheet noise, not their realisations.
  o.ukf_options.odometer_speed_sd_mps = std::max(config.odometry.speed_sd_mps, 1e-3);
  o.ukf_options.gyro_sd_radps = std::max(config.odometry.gyro_sd_radps, 1e-4);
  o.ekf_options.gyro_sd_radps = o.ukf_options.gyro_sd_radps;
  return o;
}

std::optional<tracker::nets::ChatTracker> loadChatTracker(const CosimConfig& config,
                                                          const radio::BsArray& bs) {
  if (config.tracker.vochat_model.empty() && config.tracker.vpchat_model.empty())
    return std::nullopt;
  tracker::nets::setNetThreads(1);  // the per-step budget is one core's
  std::optional<tracker::nets::ChatTracker> chat;
  try {
    chat = tracker::nets::ChatTracker::fromFiles(
        config.tracker.vochat_model, config.tracker.vpchat_model,
        tracker::LocalizationGeometry{bs, config.ego_arrays});
  } catch (const std::runtime_error& e) {
    // A missing, damaged or mismatched model file is bad input.
    throw ConfigError(std::string("tracker.vochat_model / tracker.vpchat_model: ") + e.what());
  }
  if (chat->positionFix() == tracker::nets::VpChatFix::kFused && !config.tracker.fused)
    throw ConfigError("tracker.fused = false, but tracker.vpchat_model '" +
                      config.tracker.vpchat_model +
                      "' corrects the fused pose (cosim train vp --fix fused): set "
                      "tracker.fused = true, or load a VP-ChAT trained with --fix wls");
  return chat;
}

ReceiverFacts receiverFacts(const CosimConfig& config, const radio::BsArray& bs) {
  ReceiverFacts f;
  f.base_stations[0] = bs;
  f.num_base_stations = 1;
  f.ego_arrays = config.ego_arrays;
  f.radio = config.radio;
  f.radio.seed = 0;  // the noise's realisation is not the receiver's to know
  f.dt_s = config.run.dt_s;
  const RoadPriorOfConfig road = roadPriorOf(config);
  f.road_heading_at = road.heading_at;
  f.road_start_m = road.route_start_m;
  f.road_direction_rad = road.headingAt(road.route_start_m);
  f.orientation_mode = config.tracker.orientation;
  return f;
}

ReceiverLoop::ReceiverLoop(const CosimConfig& config, const radio::BsArray& bs)
    : channel_(channelTrackerOptions(config), config.radio, bs, config.ego_arrays),
      chat_(loadChatTracker(config, bs)),
      pipeline_(tracker::LocalizationGeometry{bs, config.ego_arrays},
                receiverPipelineOptions(config), chat_ ? &*chat_ : nullptr) {}

const tracker::ReceiverOutput& ReceiverLoop::step(const radio::Measurements& measurements,
                                                  double time_s,
                                                  const tracker::OrientationInput& orientation,
                                                  const tracker::Odometry& odometry) {
  trackChannels(measurements);
  return locate(time_s, orientation, odometry);
}

void ReceiverLoop::trackChannels(const radio::Measurements& measurements) {
  const auto t0 = std::chrono::steady_clock::now();
  channel_.setPose(last_pose_);
  channel_.step(measurements);
  fmomp_ms_ = tracker::msSince(t0);
}

const tracker::ReceiverOutput& ReceiverLoop::locate(double time_s,
                                                    const tracker::OrientationInput& orientation,
                                                    const tracker::Odometry& odometry) {
  std::vector<tracker::ArrayChannelEstimate> estimates;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) estimates.push_back(channel_.estimate(a));
  tracker::ReceiverInput input;
  input.time_s = time_s;
  input.channels = tracker::nets::chatStepFromEstimates(estimates, channel_.selectedArray());
  input.orientation = orientation;
  input.odometry = odometry;
  const tracker::ReceiverOutput& out = pipeline_.step(input);
  // The receiver's own pose for the next step's channel decisions (the fused pose, the best it
  // has); none while it has no fused estimate.
  last_pose_.reset();
  if (out.fused_valid)
    last_pose_ = tracker::VehiclePoseEstimate{out.fused_m, out.fused_heading_rad};
  return out;
}

ReceiverEstimates ReceiverLoop::step(const ReceiverStepInput& input) {
  const tracker::ReceiverOutput& r =
      step(*input.measurements[0], input.time_s, input.orientation, input.odometry);
  stage_times_[0].ms = fmomp_ms_;
  stage_times_[1].ms = r.localization_ms;
  stage_times_[2].ms = r.nets_ms;
  ReceiverEstimates e;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) e.channels[a] = &channel_.estimate(a);
  e.pose = &r;
  return e;
}

ReceiverRequest ReceiverLoop::nextRequest() {
  ReceiverRequest r;
  r.beam_plans[0] = channel_.nextBeamPlans();
  r.windows[0] = channel_.nextReceiveWindows();
  return r;
}

}  // namespace canyon::cosim
