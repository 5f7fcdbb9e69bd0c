#include "cosim/loop/Gospa.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

#include "channel/bounds/OptimalAssignment.h"

namespace canyon::cosim {

bool GospaOptions::IsValid(std::string* why) const {
  if (!(cutoff > 0.0) || !std::isfinite(cutoff)) {
    if (why) *why = "cutoff must be a finite number > 0";
    return false;
  }
  if (!(order >= 1.0) || !std::isfinite(order)) {
    if (why) *why = "order must be a finite number >= 1";
    return false;
  }
  std::string inner;
  if (!distance.IsValid(&inner)) {
    if (why) *why = "distance." + inner;
    return false;
  }
  return true;
}

GospaResult gospa(const std::vector<bounds::PathPoint>& estimates,
                  const std::vector<bounds::PathPoint>& truth, const GospaOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("GospaOptions: " + why);
  const double cp = std::pow(options.cutoff, options.order);
  GospaResult r;
  r.truth_of_estimate.assign(estimates.size(), -1);
  const Eigen::Index n = static_cast<Eigen::Index>(estimates.size()),
                     m = static_cast<Eigen::Index>(truth.size());
  Eigen::MatrixXd d(n, m), cost(n, m);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < m; ++j) {
      d(i, j) = bounds::pathDistance(estimates[static_cast<std::size_t>(i)],
                                     truth[static_cast<std::size_t>(j)], options.distance);
      cost(i, j) = std::min(std::pow(d(i, j), options.order), cp);
    }
  const std::vector<int> a = bounds::optimalAssignment(cost);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int j = a[static_cast<std::size_t>(i)];
    if (j >= 0 && d(i, j) < options.cutoff) {
      r.localisation += std::pow(d(i, j), options.order);
      r.truth_of_estimate[static_cast<std::size_t>(i)] = j;
      ++r.assigned;
    }
  }
  r.num_false = static_cast<int>(n) - r.assigned;
  r.num_missed = static_cast<int>(m) - r.assigned;
  r.false_paths = 0.5 * cp * r.num_false;
  r.missed = 0.5 * cp * r.num_missed;
  r.distance = std::pow(r.localisation + r.false_paths + r.missed, 1.0 / options.order);
  return r;
}

}  // namespace canyon::cosim
