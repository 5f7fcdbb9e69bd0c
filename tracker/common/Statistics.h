#pragma once

#include <vector>

// Order statistics of error samples, one rule for the whole project: the p-th percentile
// (p in [0, 100], clamped) interpolates linearly between order statistics at rank
// p / 100 (n - 1) (numpy's default), and is NaN for no value.
namespace canyon::tracker {

/// Percentile p of `values` (any order).
double percentile(std::vector<double> values, double p);
/// Percentile p of `sorted`, which is sorted ascending (no copy).
double percentileOfSorted(const std::vector<double>& sorted, double p);

}  // namespace canyon::tracker
