#include "channel/bounds/PoseMisspecifiedBound.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "channel/bounds/StepBound.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"
#include "channel/synthesis/MeasurementSynthesizer.h"

namespace canyon::bounds {
namespace {

using channel::Path;

/// Geometric LOS paths of every array at a pose and two weaker second-order paths each.
struct Step {
  channel::PathSet paths;
  radio::Measurements measurements;
  std::array<double, radio::kNumEgoArrays> window_start_s{};
};

Step makeStep(const Eigen::Vector2d& center, double heading, double extra_delay_ns) {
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
      p.delay_s += (extra_delay_ns + 10.0 * u(rng)) * 1e-9;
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
    s.window_start_s[static_cast<std::size_t>(a)] = std::floor(los.delay_s / 1e-9 - 2.0) * 1e-9;
    windows[a] = radio::ReceiveWindow::at(s.window_start_s[static_cast<std::size_t>(a)]);
  }
  EXPECT_TRUE(synth.synthesize(s.paths, plans, windows, {0, 0.0, heading}, &s.measurements));
  return s;
}

PoseMisspecifiedBound bound(const Step& s, const Eigen::Vector2d& center, double heading,
                            int num_paths) {
  const radio::RadioOptions radio;
  const radio::BsArray bs;
  const radio::EgoArrayLayout layout;
  MisspecifiedBoundOptions o;
  o.num_paths = num_paths;
  const MisspecifiedBoundCalculator calc(radio, o);
  std::array<ArrayMisspecifiedBound, radio::kNumEgoArrays> channels;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const std::size_t ai = static_cast<std::size_t>(a);
    channels[ai] = calc.compute(
        ChannelFisher::localPaths(s.paths[ai], a, heading, s.window_start_s[ai], bs, layout), {},
        s.measurements.arrays[ai], s.measurements);
    EXPECT_TRUE(channels[ai].valid) << a;
  }
  return poseMisspecifiedBound(channels, s.window_start_s, s.paths, center, heading, 0.0, bs,
                               layout);
}

TEST(PoseMisspecifiedBound, MatchedTruthGivesThePoseCrb) {
  const Eigen::Vector2d center(104.0, -1.75);
  const double heading = 0.02;
  const Step s = makeStep(center, heading, 3.0);
  const PoseMisspecifiedBound p = bound(s, center, heading, 3);
  ASSERT_TRUE(p.valid);
  const StepBoundCalculator classic(radio::RadioOptions{}, radio::BsArray{},
                                    radio::EgoArrayLayout{});
  const StepBound c = classic.compute(s.measurements, s.paths, center, heading, 0.0);
  ASSERT_TRUE(c.pose.valid);
  EXPECT_EQ(p.los_paths, 4);
  EXPECT_LT(p.bias_position_m, 1e-3 * c.pose.position_m);
  EXPECT_NEAR(p.mcrb_position_m / c.pose.position_m, 1.0, 1e-4);
  EXPECT_NEAR(p.lb_position_m / c.pose.position_m, 1.0, 1e-4);
  EXPECT_NEAR(p.lb_heading_rad / c.pose.heading_rad, 1.0, 1e-4);
}

// The model omits a path: the pose inherits a bias, the LB exceeds the MCRB, and the bias is
// what the pseudo-true paths' geometry says (it does not depend on sigma^2: checked at the
// channel level), far above the thermal part at this link budget.
TEST(PoseMisspecifiedBound, OmittedPathBiasesThePose) {
  const Eigen::Vector2d center(104.0, -1.75);
  const double heading = 0.02;
  const Step s = makeStep(center, heading, 0.3);  // a second-order path within 0.3-10 ns
  const PoseMisspecifiedBound p = bound(s, center, heading, 2);
  ASSERT_TRUE(p.valid);
  EXPECT_GT(p.bias_position_m, 0.0);
  EXPECT_GT(p.lb_position_m, p.mcrb_position_m);
  EXPECT_NEAR(p.lb_position_m * p.lb_position_m,
              p.mcrb_position_m * p.mcrb_position_m + p.bias_position_m * p.bias_position_m,
              1e-9 * p.lb_position_m * p.lb_position_m);
  const PoseMisspecifiedBound matched = bound(s, center, heading, 3);
  EXPECT_LT(matched.bias_position_m, 1e-3 * p.bias_position_m);
}

}  // namespace
}  // namespace canyon::bounds
