#include "channel/bounds/OptimalAssignment.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <set>

#include <gtest/gtest.h>

namespace canyon::bounds {
namespace {

/// Minimum over every injective map of the smaller side into the larger (brute force).
double bruteForce(const Eigen::MatrixXd& c) {
  const bool rows_small = c.rows() <= c.cols();
  const Eigen::MatrixXd m = rows_small ? c : Eigen::MatrixXd(c.transpose());
  std::vector<int> cols(static_cast<std::size_t>(m.cols()));
  std::iota(cols.begin(), cols.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double s = 0.0;
    for (Eigen::Index i = 0; i < m.rows(); ++i) s += m(i, cols[static_cast<std::size_t>(i)]);
    best = std::min(best, s);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

TEST(OptimalAssignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial % 5, m = 1 + (trial / 5) % 6;
    Eigen::MatrixXd c(n, m);
    for (Eigen::Index i = 0; i < c.size(); ++i) c.data()[i] = u(rng);
    const std::vector<int> a = optimalAssignment(c);
    ASSERT_EQ(static_cast<int>(a.size()), n);
    std::set<int> used;
    double sum = 0.0;
    int assigned = 0;
    for (int i = 0; i < n; ++i) {
      if (a[static_cast<std::size_t>(i)] < 0) continue;
      EXPECT_TRUE(used.insert(a[static_cast<std::size_t>(i)]).second);
      sum += c(i, a[static_cast<std::size_t>(i)]);
      ++assigned;
    }
    EXPECT_EQ(assigned, std::min(n, m));
    EXPECT_NEAR(sum, bruteForce(c), 1e-9) << n << " x " << m;
  }
}

TEST(OptimalAssignment, RejectsNonFiniteCosts) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2, 2);
  c(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(optimalAssignment(c), std::invalid_argument);
  EXPECT_TRUE(optimalAssignment(Eigen::MatrixXd(0, 3)).empty());
  EXPECT_EQ(optimalAssignment(Eigen::MatrixXd(2, 0)), std::vector<int>({-1, -1}));
}

}  // namespace
}  // namespace canyon::bounds
