#include "cosim/loop/Gospa.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace canyon::cosim {
namespace {

using bounds::PathPoint;

std::vector<PathPoint> randomPaths(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<PathPoint> v;
  for (int i = 0; i < n; ++i)
    v.push_back({5e-9 + 4e-9 * u(rng), 0.5 * u(rng), 0.1 * u(rng), 0.4 * u(rng), 0.1 * u(rng)});
  return v;
}

TEST(Gospa, ZeroForIdenticalSets) {
  std::mt19937 rng(1);
  const std::vector<PathPoint> x = randomPaths(rng, 6);
  const GospaResult r = gospa(x, x, {});
  EXPECT_DOUBLE_EQ(r.distance, 0.0);
  EXPECT_EQ(r.assigned, 6);
  EXPECT_EQ(r.num_missed + r.num_false, 0);
}

TEST(Gospa, CutoffTermsForMissedAndFalsePaths) {
  GospaOptions o;
  o.cutoff = 2.0;
  const std::vector<PathPoint> truth{{1e-9, 0.1, 0.0, 0.2, 0.0}, {6e-9, -0.3, 0.05, -0.1, 0.0}};
  // One estimate exactly on the first true path: the second is missed.
  GospaResult r = gospa({truth[0]}, truth, o);
  EXPECT_EQ(r.num_missed, 1);
  EXPECT_EQ(r.num_false, 0);
  EXPECT_NEAR(r.distance, std::sqrt(0.5 * 4.0), 1e-12);
  // An estimate 10 cells away from everything is false and the true paths missed.
  const PathPoint far{40e-9, 0.1, 0.0, 0.2, 0.0};
  r = gospa({far}, truth, o);
  EXPECT_EQ(r.assigned, 0);
  EXPECT_EQ(r.num_false, 1);
  EXPECT_EQ(r.num_missed, 2);
  EXPECT_NEAR(r.distance, std::sqrt(0.5 * 4.0 * 3), 1e-12);
  // A pair 0.5 ns apart in delay only: localisation (0.5 cells)^2.
  PathPoint near = truth[1];
  near.delay_s += 0.5e-9;
  r = gospa({truth[0], near}, truth, o);
  EXPECT_EQ(r.assigned, 2);
  EXPECT_NEAR(r.localisation, 0.25, 1e-12);
  EXPECT_NEAR(r.distance, 0.5, 1e-12);
  // Empty sets.
  EXPECT_NEAR(gospa({}, truth, o).distance, std::sqrt(4.0), 1e-12);
  EXPECT_NEAR(gospa({}, {}, o).distance, 0.0, 1e-12);
}

TEST(Gospa, SymmetricAndATriangleInequalityHolds) {
  std::mt19937 rng(2);
  for (int t = 0; t < 30; ++t) {
    const std::vector<PathPoint> x = randomPaths(rng, 1 + t % 5), y = randomPaths(rng, 1 + t % 4),
                                 z = randomPaths(rng, 2 + t % 3);
    const double xy = gospa(x, y, {}).distance, yx = gospa(y, x, {}).distance;
    EXPECT_NEAR(xy, yx, 1e-12);
    // GOSPA is a metric for alpha = 2.
    EXPECT_LE(xy, gospa(x, z, {}).distance + gospa(z, y, {}).distance + 1e-12);
  }
}

TEST(Gospa, RejectsInvalidOptions) {
  GospaOptions o;
  o.cutoff = 0.0;
  EXPECT_THROW(gospa({}, {}, o), std::invalid_argument);
}

}  // namespace
}  // namespace canyon::cosim
