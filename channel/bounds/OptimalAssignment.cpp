#include "channel/bounds/OptimalAssignment.h"

#include <limits>
#include <stdexcept>

namespace canyon::bounds {
namespace {

/// Rows <= columns: the shortest-augmenting-path Hungarian method with row and column
/// potentials u, v (reduced costs c_ij - u_i - v_j >= 0, zero on the assignment).
std::vector<int> assignRowsToColumns(const Eigen::MatrixXd& c) {
  const int n = static_cast<int>(c.rows()), m = static_cast<int>(c.cols());
  const double inf = std::numeric_limits<double>::infinity();
  // 1-based with a virtual column 0, as in the classic formulation.
  std::vector<double> u(static_cast<std::size_t>(n + 1), 0.0),
      v(static_cast<std::size_t>(m + 1), 0.0);
  std::vector<int> row_of(static_cast<std::size_t>(m + 1), 0),
      way(static_cast<std::size_t>(m + 1), 0);
  for (int i = 1; i <= n; ++i) {
    row_of[0] = i;
    int j0 = 0;
    std::vector<double> min_v(static_cast<std::size_t>(m + 1), inf);
    std::vector<bool> used(static_cast<std::size_t>(m + 1), false);
    do {
      used[static_cast<std::size_t>(j0)] = true;
      const int i0 = row_of[static_cast<std::size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[static_cast<std::size_t>(j)]) continue;
        const double cur =
            c(i0 - 1, j - 1) - u[static_cast<std::size_t>(i0)] - v[static_cast<std::size_t>(j)];
        if (cur < min_v[static_cast<std::size_t>(j)]) {
          min_v[static_cast<std::size_t>(j)] = cur;
          way[static_cast<std::size_t>(j)] = j0;
        }
        if (min_v[static_cast<std::size_t>(j)] < delta) {
          delta = min_v[static_cast<std::size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[static_cast<std::size_t>(j)]) {
          u[static_cast<std::size_t>(row_of[static_cast<std::size_t>(j)])] += delta;
          v[static_cast<std::size_t>(j)] -= delta;
        } else {
          min_v[static_cast<std::size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (row_of[static_cast<std::size_t>(j0)] != 0);
    do {  // augment along the alternating path
      const int j1 = way[static_cast<std::size_t>(j0)];
      row_of[static_cast<std::size_t>(j0)] = row_of[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> out(static_cast<std::size_t>(n), -1);
  for (int j = 1; j <= m; ++j)
    if (row_of[static_cast<std::size_t>(j)] > 0)
      out[static_cast<std::size_t>(row_of[static_cast<std::size_t>(j)] - 1)] = j - 1;
  return out;
}

}  // namespace

std::vector<int> optimalAssignment(const Eigen::MatrixXd& cost) {
  if (!cost.allFinite())
    throw std::invalid_argument("optimalAssignment: the cost has a non-finite entry");
  const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
  if (n == 0) return {};
  if (m == 0) return std::vector<int>(static_cast<std::size_t>(n), -1);
  if (n <= m) return assignRowsToColumns(cost);
  // More rows than columns: assign the columns to rows and invert.
  const std::vector<int> col_to_row = assignRowsToColumns(cost.transpose());
  std::vector<int> out(static_cast<std::size_t>(n), -1);
  for (int j = 0; j < m; ++j)
    out[static_cast<std::size_t>(col_to_row[static_cast<std::size_t>(j)])] = j;
  return out;
}

}  // namespace canyon::bounds
