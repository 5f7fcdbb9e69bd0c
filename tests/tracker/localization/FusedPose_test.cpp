// Tests of the fused 4-array pose estimate (tracker/localization/FusedPose.h) on paths built
// geometrically (truth is allowed in tests): LOS and first-order reflections off the walls y = +6,
// y = -24 and the ground (LocalizationTestScene.h), BS at (120, -21, 5), the four roof arrays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "../LocalizationTestScene.h"
#include "channel/radio/Ura.h"
#include "tracker/localization/FusedPose.h"
#include "tracker/localization/FusedPoseModel.h"

namespace canyon::tracker {
namespace {

using test_scene::firstOrderPaths;

using test_scene::kPoses;
using test_scene::Pose;

constexpr double kClockError = 7.3e-9;                   // receiver clock error e, s
const double kCTOff = -kSpeedOfLight_mps * kClockError;  // v_c t_off = -v_c e

// A start 1.5 m, 2 deg and 2 m of clock away from the truth.
FusedStart perturbedStart(const Pose& pose) {
  FusedStart s;
  s.position_m = pose.centre + Eigen::Vector2d(1.2, -0.9);
  s.heading_rad = pose.heading + degToRad(2.0);
  s.c_t_off_m = kCTOff + 2.0;
  return s;
}

TEST(FusedPose, NoiseFreePathsGiveTheExactPose) {
  const LocalizationGeometry g;
  const FusedPoseEstimator fused(g);
  for (const Pose& pose : kPoses) {
    std::vector<int> kinds;
    const std::vector<LocalizationPath> paths =
        firstOrderPaths(g, pose.centre, pose.heading, kClockError, true, &kinds, nullptr);
    ASSERT_GE(paths.size(), 6u);
    const FusedPoseEstimate e = fused.solve(paths, perturbedStart(pose));
    ASSERT_TRUE(e.valid) << e.summary.reason;
    EXPECT_TRUE(e.summary.converged);
    EXPECT_LT((e.position_m - pose.centre).norm(), 1e-6);
    EXPECT_LT(std::abs(radio::wrapToPi(e.heading_rad - pose.heading)), 1e-8);
    EXPECT_NEAR(e.c_t_off_m, kCTOff, 1e-6);
    EXPECT_TRUE(e.rejected.empty());
    EXPECT_EQ(e.used.size() + e.unused.size(), paths.size());
    for (const FusedPathUse& u : e.used) {
      EXPECT_EQ(u.los, kinds[static_cast<std::size_t>(u.source_index)] == test_scene::kLos);
      EXPECT_LT(u.chi2, 1e-12);
      if (kinds[static_cast<std::size_t>(u.source_index)] == test_scene::kGroundBounce) {
        EXPECT_NEAR(u.scatter_m.z(), 0.0, 1e-6);
      }
      if (kinds[static_cast<std::size_t>(u.source_index)] == test_scene::kNorth) {
        EXPECT_NEAR(u.scatter_m.y(), 6.0, 1e-6);
      }
    }
  }
}

// d f / d x by central differences, column by column.
template <int N, class F>
Eigen::Matrix<double, 5, N> numericalJacobian(const F& f, const Eigen::Matrix<double, N, 1>& x0) {
  Eigen::Matrix<double, 5, N> j;
  for (int k = 0; k < N; ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(x0[k]));
    Eigen::Matrix<double, N, 1> xp = x0, xm = x0;
    xp[k] += h;
    xm[k] -= h;
    j.col(k) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return j;
}

TEST(FusedPose, AnEstimateOutsideThePlausibleRegionIsNone) {
  const LocalizationGeometry g;
  const Pose pose = kPoses[0];
  const std::vector<LocalizationPath> paths =
      firstOrderPaths(g, pose.centre, pose.heading, kClockError, true, nullptr, nullptr);
  FusedPoseOptions o;
  o.plausible_region.min_m = pose.centre + Eigen::Vector2d(1.0, -10.0);  // ends 1 m ahead
  o.plausible_region.max_m = pose.centre + Eigen::Vector2d(50.0, 10.0);
  const FusedPoseEstimate e = FusedPoseEstimator(g, o).solve(paths, perturbedStart(pose));
  EXPECT_FALSE(e.valid);
  EXPECT_NE(e.summary.reason.find("plausible region"), std::string::npos) << e.summary.reason;
  o.plausible_region.min_m.x() -= 2.0;  // now holds the pose
  EXPECT_TRUE(FusedPoseEstimator(g, o).solve(paths, perturbedStart(pose)).valid);
}

TEST(FusedPose, JacobiansMatchCentralDifferences) {
  const LocalizationGeometry g;
  const FusedSigmas sigmas;
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    FusedPathMeasurement m;
    m.array = trial % radio::kNumEgoArrays;
    m.los = trial % 3 == 0;
    m.pseudo_range_m = 80.0 + 10.0 * u(rng);
    m.aoa_array_local = {0.5 * u(rng), 0.2 * u(rng)};
    m.aod_bs_local = {0.6 * u(rng), 0.1 * u(rng)};
    const FusedPoseVector pose(100.0 + 50.0 * u(rng), -3.0 + 2.0 * u(rng), 0.3 * u(rng),
                               5.0 * u(rng));
    const Eigen::Vector3d s(100.0 + 40.0 * u(rng), 6.0 + 5.0 * u(rng), 3.0 + 3.0 * u(rng));
    FusedPoseJacobian jp;
    FusedScatterJacobian js;
    fusedPathResidual(g, sigmas, m, pose, s, &jp, &js);
    const auto of_pose = [&](const Eigen::Vector4d& x) {
      return fusedPathResidual(g, sigmas, m, x, s);
    };
    const auto of_scatter = [&](const Eigen::Vector3d& x) {
      return fusedPathResidual(g, sigmas, m, pose, x);
    };
    const Eigen::Matrix<double, 5, 4> np = numericalJacobian<4>(of_pose, pose);
    const Eigen::Matrix<double, 5, 3> ns = numericalJacobian<3>(of_scatter, s);
    EXPECT_LT((jp - np).norm(), 1e-5 * std::max(1.0, np.norm())) << "trial " << trial << "\n"
                                                                 << jp << "\n\n"
                                                                 << np;
    EXPECT_LT((js - ns).norm(), 1e-5 * std::max(1.0, ns.norm())) << "trial " << trial;
    if (m.los) {
      EXPECT_EQ(js.norm(), 0.0);
    }
  }
}

TEST(FusedPose, SecondOrderPathIsRejected) {
  const LocalizationGeometry g;
  const FusedPoseEstimator fused(g);
  const Pose pose = kPoses[0];
  std::vector<LocalizationPath> paths =
      firstOrderPaths(g, pose.centre, pose.heading, kClockError, true, nullptr, nullptr);
  LocalizationPath second;
  ASSERT_TRUE(
      test_scene::secondOrderPath(g, pose.centre, pose.heading, 3, 0, 1, kClockError, &second));
  second.gain_abs = 10.0 * paths[0].gain_abs;  // as strong as any LOS
  paths.push_back(second);
  const int index = static_cast<int>(paths.size()) - 1;
  // Without the outlier test (and without a robust loss) the path moves the fix.
  FusedPoseOptions plain;
  plain.loss = FusedLoss::kNone;
  plain.reject_outliers = false;
  const FusedPoseEstimate biased = FusedPoseEstimator(g, plain).solve(paths, perturbedStart(pose));
  const FusedPoseEstimate e = fused.solve(paths, perturbedStart(pose));
  ASSERT_TRUE(e.valid) << e.summary.reason;
  ASSERT_EQ(e.rejected.size(), 1u);
  EXPECT_EQ(e.rejected[0], index);
  EXPECT_LT((e.position_m - pose.centre).norm(), 1e-6);
  EXPECT_LT(std::abs(e.heading_rad - pose.heading), 1e-8);
  if (biased.valid) {
    EXPECT_GT((biased.position_m - pose.centre).norm(), 1e-3);
  }
}

TEST(FusedPose, WrongDelayIsRejected) {
  const LocalizationGeometry g;
  const FusedPoseEstimator fused(g);
  for (const Pose& pose : kPoses) {
    std::vector<int> kinds;
    std::vector<LocalizationPath> paths =
        firstOrderPaths(g, pose.centre, pose.heading, kClockError, true, &kinds, nullptr);
    int wrong = -1;
    for (std::size_t i = 0; i < paths.size() && wrong < 0; ++i)
      if (kinds[i] == test_scene::kLos) wrong = static_cast<int>(i);
    ASSERT_GE(wrong, 0);
    paths[static_cast<std::size_t>(wrong)].delay_rx_s += 10e-9;  // 3 m too long
    const FusedPoseEstimate e = fused.solve(paths, perturbedStart(pose));
    ASSERT_TRUE(e.valid) << e.summary.reason;
    ASSERT_EQ(e.rejected.size(), 1u);
    EXPECT_EQ(e.rejected[0], wrong);
    EXPECT_LT((e.position_m - pose.centre).norm(), 1e-6);
  }
}

// The covariance (scatter points marginalised) against the spread of the estimates over noisy
// draws with the options' sigmas.
TEST(FusedPose, CovarianceMatchesMonteCarloSpread) {
  const LocalizationGeometry g;
  FusedPoseOptions options;
  const FusedPoseEstimator fused(g, options);
  const Pose pose = kPoses[1];
  const std::vector<LocalizationPath> exact =
      firstOrderPaths(g, pose.centre, pose.heading, kClockError, true, nullptr, nullptr);
  std::mt19937 rng(777);
  std::normal_distribution<double> n(0.0, 1.0);
  constexpr int kDraws = 400;
  Eigen::Matrix4d scatter = Eigen::Matrix4d::Zero();
  Eigen::Matrix4d predicted = Eigen::Matrix4d::Zero();
  int valid = 0;
  for (int k = 0; k < kDraws; ++k) {
    std::vector<LocalizationPath> paths = exact;
    for (LocalizationPath& p : paths) {
      p.delay_rx_s += options.sigmas.range_m / kSpeedOfLight_mps * n(rng);
      p.aoa_array_local.az_rad += options.sigmas.aoa_rad * n(rng);
      p.aoa_array_local.el_rad += options.sigmas.aoa_rad * n(rng);
      p.aod_bs_local.az_rad += options.sigmas.aod_rad * n(rng);
      p.aod_bs_local.el_rad += options.sigmas.aod_rad * n(rng);
    }
    const FusedPoseEstimate e = fused.solve(paths, perturbedStart(pose));
    if (!e.valid) continue;
    ++valid;
    const Eigen::Vector4d err(e.position_m.x() - pose.centre.x(),
                              e.position_m.y() - pose.centre.y(),
                              radio::wrapToPi(e.heading_rad - pose.heading), e.c_t_off_m - kCTOff);
    scatter += err * err.transpose();
    predicted += e.covariance;
  }
  ASSERT_GE(valid, kDraws * 95 / 100);
  scatter /= valid;
  predicted /= valid;
  for (int i = 0; i < 4; ++i) {
    const double ratio = std::sqrt(scatter(i, i) / predicted(i, i));
    EXPECT_GT(ratio, 0.8) << "state " << i;
    EXPECT_LT(ratio, 1.25) << "state " << i;
  }
  // The heading is observed well: below a degree at these sigmas.
  EXPECT_LT(std::sqrt(predicted(2, 2)), degToRad(1.0));
}

TEST(FusedPose, TooFewPathsGiveNoEstimateWithReason) {
  const LocalizationGeometry g;
  const FusedPoseEstimator fused(g);
  const Pose pose = kPoses[0];
  const FusedPoseEstimate none = fused.solve({}, perturbedStart(pose));
  EXPECT_FALSE(none.valid);
  EXPECT_NE(none.summary.reason.find("too few paths"), std::string::npos) << none.summary.reason;
  FusedStart bad = perturbedStart(pose);
  bad.heading_rad = std::nan("");
  const FusedPoseEstimate nan_start = fused.solve(
      firstOrderPaths(g, pose.centre, pose.heading, kClockError, true, nullptr, nullptr), bad);
  EXPECT_FALSE(nan_start.valid);
  EXPECT_NE(nan_start.summary.reason.find("start"), std::string::npos);
}

TEST(FusedPose, NonFinitePathIsLeftOut) {
  const LocalizationGeometry g;
  const FusedPoseEstimator fused(g);
  const Pose pose = kPoses[2];
  std::vector<LocalizationPath> paths =
      firstOrderPaths(g, pose.centre, pose.heading, kClockError, true, nullptr, nullptr);
  paths[1].aod_bs_local.el_rad = std::nan("");
  const FusedPoseEstimate e = fused.solve(paths, perturbedStart(pose));
  ASSERT_TRUE(e.valid) << e.summary.reason;
  EXPECT_NE(std::find(e.unused.begin(), e.unused.end(), 1), e.unused.end());
  EXPECT_LT((e.position_m - pose.centre).norm(), 1e-6);
}

TEST(FusedPose, OptionErrorsNameTheField) {
  const auto message = [](const FusedPoseOptions& o) {
    try {
      FusedPoseEstimator e(LocalizationGeometry{}, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  FusedPoseOptions o;
  o.sigmas.range_m = 0.0;
  EXPECT_NE(message(o).find("FusedPoseOptions::sigmas.range_m"), std::string::npos) << message(o);
  o = {};
  o.loss_scale = -1.0;
  EXPECT_NE(message(o).find("loss_scale"), std::string::npos);
  o = {};
  o.outlier_probability = 1.0;
  EXPECT_NE(message(o).find("outlier_probability"), std::string::npos);
  o = {};
  o.max_iterations = 0;
  EXPECT_NE(message(o).find("max_iterations"), std::string::npos);
  o = {};
  o.los_angle_tolerance_rad = 2.0;
  EXPECT_NE(message(o).find("los_angle_tolerance_rad"), std::string::npos);
  o = {};
  o.plausible_region.min_m.x() = 10.0;
  o.plausible_region.max_m.x() = 10.0;  // empty
  EXPECT_NE(message(o).find("FusedPoseOptions::plausible_region"), std::string::npos);
  o = {};
  o.plausible_region.min_m.y() = std::nan("");
  EXPECT_NE(message(o).find("plausible_region"), std::string::npos);
  EXPECT_TRUE(FusedPoseOptions{}.IsValid(nullptr));
}

}  // namespace
}  // namespace canyon::tracker
