#pragma once

#include <string>
#include <vector>

#include "channel/bounds/PathDistance.h"

// The generalized optimal sub-pattern assignment metric (GOSPA, Garcia-Fernandez,
// Rahmathullah, Svensson, IEEE TSP 2017 / arXiv 1601.05585, alpha = 2) between the estimated
// and the true paths of one array and step, on the normalised path distance (PathDistance.h):
//   d_p^(c)(X, Y) = [ min_gamma sum_{(i,j) in gamma} d(x_i, y_j)^p + c^p / 2 (|X| + |Y| - 2
//   |gamma|) ]^(1/p),
// gamma a one-to-one assignment of pairs with d < c. The three terms are the localisation of
// the assigned pairs, the missed true paths (c^p / 2 each) and the false estimates (c^p / 2
// each). The optimal gamma is a Hungarian assignment on min(d^p, c^p) (a pair at d >= c costs
// what leaving both unassigned costs).
namespace canyon::cosim {

struct GospaOptions {
  double cutoff = 2.0;  ///< c, in the normalised distance (resolution cells), > 0
  double order = 2.0;   ///< p, >= 1
  bounds::PathDistanceOptions distance;
  bool IsValid(std::string* why) const;
};

struct GospaResult {
  double distance = 0.0;      ///< d_p^(c)
  double localisation = 0.0;  ///< sum over the assigned pairs of d^p
  double missed = 0.0;        ///< c^p / 2 per missed true path
  double false_paths = 0.0;   ///< c^p / 2 per false estimate
  int assigned = 0, num_missed = 0, num_false = 0;
  /// Per estimate the true path it is assigned to (d < c), -1 for a false estimate.
  std::vector<int> truth_of_estimate;
};

/// Throws std::invalid_argument for invalid options.
GospaResult gospa(const std::vector<bounds::PathPoint>& estimates,
                  const std::vector<bounds::PathPoint>& truth, const GospaOptions& options);

}  // namespace canyon::cosim
