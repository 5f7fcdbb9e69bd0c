// plugin_loop: another simulator's step loop that uses canyon-cosim as a library. The host owns
// the world (here: an ego car on a straight line and one other car) and its clock; every 10 ms
// step it asks canyon-cosim for
//   1. the true multipath channel     channel::ImageMethodTracer       (ground truth),
//   2. the receiver's measurements    radio::MeasurementSynthesizer    (truth -> measurements),
//   3. the channel estimate and fix   tracker::ChannelTracker (F-MOMP on the four roof arrays)
//                                     + tracker::SingleShotLocalizer (WLS),
// and prints the position error of every step against its own truth. The tracker sees the
// measurements, the time and a heading from the host's own heading sensor only.
//
//   plugin_loop [--buildings FILE.poly.xml | --one-building] [--steps N]
//
// Defaults: the installed urban-canyon buildings, 50 steps. See README.md and docs/library.md.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/TrafficSnapshot.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"
#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/Scene.h"
#include "channel/raytrace/SceneLoader.h"
#include "channel/synthesis/MeasurementSynthesizer.h"
#include "tracker/fmomp/ChannelEstimate.h"
#include "tracker/fmomp/ChannelTracker.h"
#include "tracker/localization/OrientationCompensation.h"
#include "tracker/localization/PathSelection.h"
#include "tracker/localization/WlsLocalizer.h"

#ifndef PLUGIN_LOOP_DEFAULT_BUILDINGS
#define PLUGIN_LOOP_DEFAULT_BUILDINGS ""
#endif

namespace {

using namespace canyon;

struct Options {
  /// Building polygons (SUMO additional file); empty: one building made in code.
  std::string buildings_file = PLUGIN_LOOP_DEFAULT_BUILDINGS;
  int steps = 50;      ///< host steps, >= 1
  double dt_s = 0.01;  ///< host step, s (the paper's 10 ms)
};

Options parseArgs(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--buildings" && i + 1 < argc) {
      o.buildings_file = argv[++i];
    } else if (arg == "--one-building") {
      o.buildings_file.clear();
    } else if (arg == "--steps" && i + 1 < argc) {
      const std::string v = argv[++i];
      std::size_t used = 0;
      try {
        o.steps = std::stoi(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v.size() || o.steps < 1 || o.steps > 100000)
        throw std::invalid_argument("--steps " + v + ": expected an integer in [1, 100000]");
    } else {
      throw std::invalid_argument("unknown or incomplete argument '" + arg +
                                  "'; usage: plugin_loop [--buildings FILE.poly.xml | "
                                  "--one-building] [--steps N]");
    }
  }
  return o;
}

/// The host's own geometry turned into canyon-cosim's: one concrete block north of the road.
channel::Scene oneBuildingScene() {
  channel::Scene scene;  // the ground plane z = 0
  channel::Building block;
  block.id = "block";
  block.footprint_world_m = {{90.0, 6.0}, {150.0, 6.0}, {150.0, 26.0}, {90.0, 26.0}};
  block.height_m = 20.0;
  block.material = channel::MaterialId::kConcrete;
  std::string why;
  if (!channel::Scene::checkFootprint(block.footprint_world_m, nullptr, &why))
    throw std::logic_error("block footprint: " + why);
  scene.addBuilding(block);
  return scene;
}

/// The host simulator's world: its truth, which it keeps to itself.
struct HostWorld {
  Eigen::Vector2d ego_start_m{100.0, -1.75};  ///< the 60 km/h lane's centreline
  double ego_speed_mps = 60.0 / 3.6;          ///< the lane's speed limit
  double ego_heading_rad = 0.0;               ///< along the road (+x)
  Eigen::Vector2d car_start_m{95.0, -5.25};   ///< a car on the next lane
  double car_speed_mps = 50.0 / 3.6;          ///< slower: the ego overtakes it

  channel::TrafficSnapshot at(int step, double time_s) const {
    channel::TrafficSnapshot s;
    s.step = step;
    s.time_s = time_s;
    s.ego.center_world_m = ego_start_m + Eigen::Vector2d(ego_speed_mps * time_s, 0.0);
    s.ego.heading_rad = ego_heading_rad;
    channel::VehicleBox car;
    car.id = "car1";
    car.type = "car";
    car.center_world_m = car_start_m + Eigen::Vector2d(car_speed_mps * time_s, 0.0);
    s.others.push_back(car);  // default box: 5 x 2 x 1.6 m
    return s;
  }
};

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

int run(const Options& o) {
  // Static, known facts shared by the truth side and the receiver: BS array, roof arrays,
  // radio parameters (the paper's defaults).
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  radio::RadioOptions radio;
  radio.seed = 1;

  // Truth side: the scene and the ray tracer, the measurement synthesizer.
  channel::Scene scene =
      o.buildings_file.empty() ? oneBuildingScene() : channel::loadScene(o.buildings_file);
  const channel::ImageMethodTracerOptions tracer_options;  // LOS + reflections up to order 2
  std::string why;
  if (!tracer_options.IsValidFor(scene, &why)) throw std::invalid_argument("ray tracer: " + why);
  channel::ImageMethodTracer tracer(std::move(scene), bs, layout, tracer_options);
  radio::MeasurementSynthesizer synthesizer(radio, bs, layout);

  // Receiver side: measurements in, a position out.
  tracker::ChannelTracker channel_tracker(tracker::ChannelTrackerOptions{}, radio, bs, layout);
  tracker::SingleShotLocalizer localizer(tracker::LocalizationGeometry{bs, layout});

  // The host's heading sensor (a compass / IMU model): its estimate is the tracker's
  // orientation input (OrientationMode::kEstimated).
  std::mt19937_64 sensor_rng(7);
  std::normal_distribution<double> heading_noise_rad(0.0, degToRad(0.5));

  const HostWorld world;
  std::printf("plugin_loop: %s, %zu buildings, %d steps of %.0f ms\n",
              o.buildings_file.empty() ? "one building made in code" : o.buildings_file.c_str(),
              tracer.scene().buildings().size(), o.steps, o.dt_s * 1e3);
  channel::PathSet paths;
  radio::Measurements measurements;
  std::vector<double> errors_m;
  double final_error_m = std::nan("");
  for (int step = 0; step < o.steps; ++step) {
    const double t_s = step * o.dt_s;
    const channel::TrafficSnapshot truth = world.at(step, t_s);

    // 1. Ray tracer: the true paths BS -> each roof array.
    tracer.paths(truth, &paths);
    // 2. Radio: the measurements of the beams and windows the receiver asked for last step.
    const radio::SynthesisStep synthesis{step, t_s, truth.ego.heading_rad};
    if (!synthesizer.synthesize(paths, channel_tracker.nextBeamPlans(),
                                channel_tracker.nextReceiveWindows(), synthesis, &measurements))
      throw std::logic_error("the synthesizer rejected the tracker's beam plans");
    // 3. Tracker: F-MOMP on the four arrays, then the single-shot WLS fix.
    const int selected = channel_tracker.step(measurements);
    std::vector<tracker::ArrayChannelEstimate> estimates;
    int detected = 0;
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      estimates.push_back(channel_tracker.estimate(a));
      detected += estimates.back().num_detected;
    }
    const tracker::OrientationInput heading =
        tracker::OrientationInput::estimated(truth.ego.heading_rad + heading_noise_rad(sensor_rng));
    const tracker::SingleShotResult fix =
        localizer.step(t_s, tracker::localizationPathsFromEstimates(estimates), heading);

    // The host compares with its own truth.
    if (fix.fix.ok()) {
      const double error_m = (fix.fix.position_m - truth.ego.center_world_m).norm();
      errors_m.push_back(error_m);
      final_error_m = error_m;
      std::printf("step %3d t_s=%.2f array=%d detected=%d fix=ok x_m=%.2f y_m=%.2f error_m=%.3f\n",
                  step, t_s, selected, detected, fix.fix.position_m.x(), fix.fix.position_m.y(),
                  error_m);
    } else {
      std::printf("step %3d t_s=%.2f array=%d detected=%d fix=none (%s)\n", step, t_s, selected,
                  detected, fix.fix.reason.c_str());
    }
  }
  std::printf("plugin_loop: steps=%d fixes=%zu median_error_m=%.3f final_error_m=%.3f\n", o.steps,
              errors_m.size(), median(errors_m), final_error_m);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parseArgs(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plugin_loop: %s\n", e.what());
    return 2;
  }
}
