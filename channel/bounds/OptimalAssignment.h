#pragma once

#include <vector>

#include <Eigen/Core>

// Minimum-cost one-to-one assignment of the rows of a cost matrix to its columns (Hungarian
// method with potentials, Kuhn 1955 / Munkres 1957, O(n^2 m) for n <= m rows). Used to pair
// pseudo-true paths with true paths (MisspecifiedBound) and in the GOSPA metric; the sizes are
// the paths of one array (tens), for which an exact O(n^3) method costs microseconds.
namespace canyon::bounds {

/// For every row of `cost` (n x m, finite), the column assigned to it, every column used at
/// most once, minimising the summed cost; when n > m, n - m rows get -1. Throws
/// std::invalid_argument for a non-finite entry.
std::vector<int> optimalAssignment(const Eigen::MatrixXd& cost);

}  // namespace canyon::bounds
