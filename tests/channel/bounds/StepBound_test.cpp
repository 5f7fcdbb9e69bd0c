#include "channel/bounds/StepBound.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

namespace canyon::bounds {
namespace {

using channel::Path;

/// Geometric LOS paths of every array at a pose and two weaker random paths each.
struct Step {
  channel::PathSet paths;
  radio::Measurements measurements;
};

Step makeStep(const Eigen::Vector2d& center, double heading) {
  radio::RadioOptions radio;
  radio.add_noise = false;
  radio.clock_offset_initial_sd_s = 0.0;
  radio.clock_drift_ppm = 0.0;
  radio::MeasurementSynthesizer synth(radio);
  const radio::BsArray& bs = synth.bs();
  const radio::EgoArrayLayout& layout = synth.layout();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Step s;
  std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const Eigen::Vector3d d = layout.worldPosition(a, center, heading) - bs.position_world_m;
    Path los;
    los.gain = std::polar(1e-6, 0.4 * a);
    los.delay_s = d.norm() / kSpeedOfLight_mps;
    los.aod_az_rad = std::atan2(d.y(), d.x());
    los.aod_el_rad = std::asin(d.z() / d.norm());
    los.aoa_az_rad = std::atan2(-d.y(), -d.x());
    los.aoa_el_rad = -los.aod_el_rad;
    s.paths[a].push_back(los);
    for (int l = 0; l < 2; ++l) {
      Path p = los;
      p.gain = std::polar(3e-7 * (0.5 + u(rng)), 6.0 * u(rng));
      p.delay_s += (3.0 + 10.0 * u(rng)) * 1e-9;
      p.aod_az_rad += 0.2 * (u(rng) - 0.5);
      p.aoa_az_rad += 0.6 * (u(rng) - 0.5);
      p.order = 2;
      s.paths[a].push_back(p);
    }
    std::vector<radio::PathDirections> estimates;
    for (const Path& p : s.paths[a])
      estimates.push_back(
          {radio::bsLocalFromGlobal(bs, {p.aod_az_rad, p.aod_el_rad}),
           radio::egoLocalFromGlobal(layout, a, heading, {p.aoa_az_rad, p.aoa_el_rad})});
    plans[a] = radio::BeamPlan::tracking(estimates, 12, radio.num_streams, bs.shape, layout.shape);
    windows[a] = radio::ReceiveWindow::at(std::floor(los.delay_s / 1e-9 - 2.0) * 1e-9);
  }
  EXPECT_TRUE(synth.synthesize(s.paths, plans, windows, {0, 0.0, heading}, &s.measurements));
  return s;
}

TEST(StepBound, SameResultOnOneAndTwoThreadsAndLosReferencePaths) {
  const Eigen::Vector2d center(104.0, -1.75);
  const double heading = 0.02;
  const Step s = makeStep(center, heading);
  const radio::RadioOptions radio;
  const StepBoundCalculator calc(radio, radio::BsArray{}, radio::EgoArrayLayout{});
  const StepBound one = calc.compute(s.measurements, s.paths, center, heading, 0.0, 1);
  const StepBound two = calc.compute(s.measurements, s.paths, center, heading, 0.0, 2);
  ASSERT_TRUE(one.pose.valid);
  EXPECT_EQ(one.pose.position_m, two.pose.position_m);
  EXPECT_EQ(one.pose.heading_rad, two.pose.heading_rad);
  EXPECT_EQ(one.pose.clock_s, two.pose.clock_s);
  EXPECT_EQ(one.pose.los_paths, 4);
  EXPECT_EQ(one.pose.reflection_paths, 0);  // the others are second order: nuisance
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    EXPECT_EQ(one.reference_path_index[static_cast<std::size_t>(a)], 0) << a;
    EXPECT_TRUE(one.reference_path_los[static_cast<std::size_t>(a)]);
    EXPECT_EQ(one.reference_path[static_cast<std::size_t>(a)].delay_s,
              two.reference_path[static_cast<std::size_t>(a)].delay_s);
  }
  // With the heading known the position bound can only be smaller.
  EXPECT_LE(one.pose.position_known_heading_m, one.pose.position_m);
}

}  // namespace
}  // namespace canyon::bounds
