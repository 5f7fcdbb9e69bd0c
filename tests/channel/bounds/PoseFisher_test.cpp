#include "channel/bounds/PoseFisher.h"

#include <cmath>

#include <gtest/gtest.h>

#include "channel/bounds/FisherAlgebra.h"
#include "channel/radio/Constants.h"

namespace canyon::bounds {
namespace {

const radio::BsArray kBs{};
const radio::EgoArrayLayout kLayout{};

/// Central differences of f over [x, y, heading, b] (and a scatterer), away from wraps.
template <class F>
Eigen::MatrixXd numerical(F f, const Eigen::VectorXd& x0) {
  const Vector5d p0 = f(x0);
  Eigen::MatrixXd j(5, x0.size());
  for (Eigen::Index k = 0; k < x0.size(); ++k) {
    const double h = k == 2 ? 1e-7 : 1e-5;
    Eigen::VectorXd plus = x0, minus = x0;
    plus[k] += h;
    minus[k] -= h;
    j.col(k) = (f(plus) - f(minus)) / (2.0 * h);
  }
  (void)p0;
  return j;
}

PoseState state(const Eigen::VectorXd& x) {
  return PoseState{Eigen::Vector2d(x[0], x[1]), x[2], x[3]};
}

TEST(PoseFisher, LosJacobianMatchesNumerical) {
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    Eigen::VectorXd x0(4);
    x0 << 97.3, -1.9, 0.07, 2.5;
    const Eigen::MatrixXd num = numerical(
        [&](const Eigen::VectorXd& x) { return losParameters(state(x), a, kBs, kLayout); }, x0);
    const Eigen::MatrixXd ana = losJacobian(state(x0), a, kBs, kLayout);
    for (int r = 0; r < 5; ++r)
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(ana(r, c), num(r, c), 1e-6 * (std::abs(num(r, c)) + (r == 0 ? 1e-9 : 1e-3)))
            << "array " << a << " (" << r << ", " << c << ")";
  }
}

TEST(PoseFisher, ReflectionJacobianMatchesNumerical) {
  const Eigen::Vector3d scatterer(110.0, 6.0, 3.0);  // a wall point on the far side
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    Eigen::VectorXd x0(7);
    x0 << 131.0, -1.6, -0.04, -1.0, scatterer;
    const Eigen::MatrixXd num = numerical(
        [&](const Eigen::VectorXd& x) {
          return reflectionParameters(state(x), x.tail<3>(), a, kBs, kLayout);
        },
        x0);
    const Eigen::MatrixXd ana = reflectionJacobian(state(x0), scatterer, a, kBs, kLayout);
    for (int r = 0; r < 5; ++r)
      for (int c = 0; c < 7; ++c)
        EXPECT_NEAR(ana(r, c), num(r, c), 1e-6 * (std::abs(num(r, c)) + (r == 0 ? 1e-9 : 1e-3)))
            << "array " << a << " (" << r << ", " << c << ")";
  }
}

TEST(PoseFisher, SingleBounceScattererLiesOnBothRays) {
  const Eigen::Vector3d s(110.0, 6.0, 3.0);
  const Eigen::Vector3d r_a = kLayout.worldPosition(0, Eigen::Vector2d(100.0, -1.75), 0.02);
  channel::Path p;
  const Eigen::Vector3d from_bs = s - kBs.position_world_m;
  p.aod_az_rad = std::atan2(from_bs.y(), from_bs.x());
  p.aod_el_rad = std::asin(from_bs.z() / from_bs.norm());
  p.delay_s = (from_bs.norm() + (s - r_a).norm()) / kSpeedOfLight_mps;
  p.order = 1;
  const auto found = singleBounceScatterer(p, r_a, kBs);
  ASSERT_TRUE(found.has_value());
  EXPECT_LT((*found - s).norm(), 1e-6);
}

// One LOS path per array with a diagonal channel information: the pose information is
// sum_a T_a^T G T_a, and removing the clock equals the Schur complement of the 4 x 4.
TEST(PoseFisher, LosOnlyBoundIsTheInverseOfTheSummedInformation) {
  const Eigen::Vector2d center(95.0, -1.75);
  const double heading = 0.03;
  std::array<ArrayChannelFisher, radio::kNumEgoArrays> channels;
  channel::PathSet paths;
  Eigen::Matrix<double, 5, 5> g = Eigen::Matrix<double, 5, 5>::Zero();
  g.diagonal() << 1.0 / std::pow(3e-12, 2), 1.0 / std::pow(1e-3, 2), 1.0 / std::pow(2e-3, 2),
      1.0 / std::pow(5e-4, 2), 1.0 / std::pow(7e-4, 2);
  Eigen::Matrix4d expected = Eigen::Matrix4d::Zero();
  for (int a : {0, 2}) {  // front and right see the LOS
    channels[static_cast<std::size_t>(a)].paths = {0};
    channels[static_cast<std::size_t>(a)].information = g;
    paths[static_cast<std::size_t>(a)].resize(1);  // order 0
    const Eigen::Matrix<double, 5, 4> t =
        losJacobian(PoseState{center, heading, 0.0}, a, kBs, kLayout);
    expected += t.transpose() * g * t;
  }
  const PoseBound b = poseBound(channels, paths, center, heading, kBs, kLayout);
  ASSERT_TRUE(b.valid);
  EXPECT_EQ(b.los_paths, 2);
  EXPECT_EQ(b.reflection_paths, 0);
  Eigen::MatrixXd cov;
  ASSERT_TRUE(inverseInformation(expected, &cov));
  EXPECT_NEAR(b.position_m, std::sqrt(cov(0, 0) + cov(1, 1)), 1e-9 * b.position_m);
  EXPECT_NEAR(b.heading_rad, std::sqrt(cov(2, 2)), 1e-9 * b.heading_rad);
  EXPECT_NEAR(b.clock_s, std::sqrt(cov(3, 3)) / kSpeedOfLight_mps, 1e-9 * b.clock_s);
  EXPECT_LE(b.position_known_heading_m, b.position_m);
  // Half the information everywhere: the standard deviations grow by sqrt(2).
  for (int a : {0, 2}) channels[static_cast<std::size_t>(a)].information *= 0.5;
  const PoseBound half = poseBound(channels, paths, center, heading, kBs, kLayout);
  EXPECT_NEAR(half.position_m / b.position_m, std::sqrt(2.0), 1e-9);
}

TEST(PoseFisher, NoPathsNoBound) {
  std::array<ArrayChannelFisher, radio::kNumEgoArrays> channels;
  const PoseBound b = poseBound(channels, {}, Eigen::Vector2d(90, -1.75), 0.0, kBs, kLayout);
  EXPECT_FALSE(b.valid);
  EXPECT_TRUE(std::isnan(b.position_m));
}

}  // namespace
}  // namespace canyon::bounds
