// Orientation compensation (Sec. III-C): local -> global angles and the three modes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "../LocalizationTestScene.h"
#include "tracker/localization/OrientationCompensation.h"
#include "tracker/localization/WlsLocalizer.h"

namespace canyon::tracker {

namespace {

TEST(OrientationCompensation, GlobalAnglesAreLocalPlusYawPlusHeading) {
  const LocalizationGeometry g;
  const double heading = 0.3;
  std::vector<LocalizationPath> paths(radio::kNumEgoArrays);
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    paths[a].array = a;
    paths[a].gain_abs = 1e-5;
    paths[a].delay_rx_s = 100e-9;
    paths[a].aoa_array_local = {0.2, 0.1};
    paths[a].aod_bs_local = {-0.4, -0.2};
  }
  const CompensationResult c =
      compensateOrientation(paths, OrientationInput::estimated(heading), g);
  ASSERT_TRUE(c.ok);
  ASSERT_EQ(c.paths.size(), 4u);
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const GlobalPath& p = c.paths[a];
    const double yaw = g.ego.arrays[a].boresight_yaw_vehicle_rad;
    EXPECT_NEAR(p.aoa_global.az_rad, radio::wrapToPi(0.2 + yaw + heading), 1e-12) << a;
    EXPECT_NEAR(p.aoa_global.el_rad, 0.1, 1e-15);
    EXPECT_NEAR(p.aod_global.az_rad, -0.4 + kPi / 2, 1e-12);
    EXPECT_NEAR(p.aod_global.el_rad, -0.2, 1e-15);
    EXPECT_NEAR(p.theta.norm(), 1.0, 1e-12);
    EXPECT_NEAR(p.theta.z(), std::sin(0.1), 1e-12);
    EXPECT_NEAR(p.pseudo_range_m, kSpeedOfLight_mps * 100e-9, 1e-9);
    // Array offset rotated by the heading.
    const Eigen::Vector2d& o = g.ego.arrays[a].offset_vehicle_m;
    EXPECT_NEAR(p.array_offset_world_m.x(), std::cos(heading) * o.x() - std::sin(heading) * o.y(),
                1e-12);
    EXPECT_NEAR(p.array_offset_world_m.y(), std::sin(heading) * o.x() + std::cos(heading) * o.y(),
                1e-12);
  }
}

TEST(OrientationCompensation, ModesAndNoDefaultToTruth) {
  double h = 0.0;
  std::string why;
  // The default input has no heading: compensation refuses instead of assuming one.
  const OrientationInput def{};
  EXPECT_EQ(def.mode, OrientationMode::kEstimated);
  EXPECT_FALSE(compensationHeading(def, &h, &why));
  EXPECT_NE(why.find("estimated"), std::string::npos) << why;
  EXPECT_FALSE(compensateOrientation({}, def, LocalizationGeometry{}).ok);

  EXPECT_TRUE(compensationHeading(OrientationInput::estimated(0.25), &h, &why));
  EXPECT_DOUBLE_EQ(h, 0.25);
  EXPECT_TRUE(compensationHeading(OrientationInput::trueOrientationForEvaluation(-0.1), &h, &why));
  EXPECT_DOUBLE_EQ(h, -0.1);
  EXPECT_TRUE(compensationHeading(OrientationInput::none(), &h, &why));
  EXPECT_DOUBLE_EQ(h, 0.0);
  EXPECT_TRUE(compensationHeading(OrientationInput::none(0.05), &h, &why));
  EXPECT_DOUBLE_EQ(h, 0.05);
  OrientationInput bad = OrientationInput::trueOrientationForEvaluation(std::nan(""));
  EXPECT_FALSE(compensationHeading(bad, &h, &why));
  EXPECT_STREQ(toString(OrientationMode::kTrueOrientationForEvaluation),
               "true_orientation_for_evaluation");
}

TEST(OrientationCompensation, InvalidPathsAreSkipped) {
  std::vector<LocalizationPath> paths(3);
  for (LocalizationPath& p : paths) {
    p.gain_abs = 1e-5;
    p.delay_rx_s = 80e-9;
  }
  paths[1].array = 7;
  paths[2].aoa_array_local.az_rad = std::nan("");
  const CompensationResult c =
      compensateOrientation(paths, OrientationInput::estimated(0.0), LocalizationGeometry{});
  ASSERT_TRUE(c.ok);
  ASSERT_EQ(c.paths.size(), 1u);
  EXPECT_EQ(c.paths[0].source_index, 0);
  EXPECT_EQ(c.invalid_indices, (std::vector<int>{1, 2}));
}

// The three modes end to end: with the heading the fix is exact; a small heading error gives a
// small error; without compensation the AoAs are off by the heading. LOS rows do not use the AoA
// (their d_l column is dropped), so the damage shows most without LOS.
TEST(OrientationCompensation, ModesInTheWls) {
  const LocalizationGeometry g;
  const Eigen::Vector2d centre(95.0, -1.75);
  const double heading = 0.1;
  std::vector<int> kinds;
  std::vector<LocalizationPath> all =
      test_scene::firstOrderPaths(g, centre, heading, 5e-9, true, &kinds, nullptr);
  std::vector<LocalizationPath> nlos;  // reflections only
  for (size_t i = 0; i < all.size(); ++i)
    if (kinds[i] != 0) nlos.push_back(all[i]);
  const WlsLocalizer wls(g);
  auto error = [&](const std::vector<LocalizationPath>& paths, const OrientationInput& in) {
    const CompensationResult c = compensateOrientation(paths, in, g);
    EXPECT_TRUE(c.ok);
    const WlsFix f = wls.solve(c.paths);
    return f.ok() ? (f.position_m - centre).norm() : std::numeric_limits<double>::infinity();
  };
  for (const std::vector<LocalizationPath>* paths : {&all, &nlos}) {
    const double e_true = error(*paths, OrientationInput::trueOrientationForEvaluation(heading));
    const double e_est = error(*paths, OrientationInput::estimated(heading + degToRad(0.5)));
    const double e_none = error(*paths, OrientationInput::none());
    EXPECT_LT(e_true, 1e-6);
    EXPECT_LT(e_est, 0.5);
    EXPECT_GT(e_none, 5.0 * e_est);
    if (paths == &nlos) {
      EXPECT_GT(e_none, 2.0);
    }
    std::printf(
        "[ report ] %s, heading 0.1 rad: error with true heading %.1e m, estimate + 0.5 "
        "deg %.3f m, no compensation %.3f m\n",
        paths == &all ? "LOS + reflections" : "reflections only", e_true, e_est, e_none);
  }
}

}  // namespace
}  // namespace canyon::tracker
