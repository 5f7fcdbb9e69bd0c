#include "cosim/records/SummaryFile.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numeric>

#include "cosim/records/OrderedJsonFile.h"
#include "tracker/common/Statistics.h"

namespace canyon::cosim {
namespace {

using nlohmann::ordered_json;

/// Whole and small enough for an exact int64 (the old writer's test for printing an integer).
bool isWhole(double v) {
  return v == std::floor(v) && std::abs(v) < 1e15;
}

/// A number as summary.json has always written it: whole numbers as integers, others to printf's
/// %.6g. Six digits are more than the metrics resolve, keep the file readable, and keep it
/// comparable as text with the summaries in results/. The value stored is the double nearest the
/// six-digit decimal; nlohmann's Grisu2 prints that shortest for about 999 in 1000 of them, the
/// others as the same double in 17 digits (0.244269 -> 0.24426899999999999).
ordered_json summaryNumber(double v) {
  if (!std::isfinite(v)) return nullptr;
  if (isWhole(v)) return static_cast<std::int64_t>(v);
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  const double rounded = std::strtod(text, nullptr);
  // %.6g may round to a whole number (0.9999999 -> "1"): written without a ".0", as before.
  if (isWhole(rounded)) return static_cast<std::int64_t>(rounded);
  return rounded;
}

/// Every float below `j` in the summary style; integers, strings and nulls as they are.
void roundNumbers(ordered_json* j) {
  if (j->is_structured()) {
    for (ordered_json& child : *j) roundNumbers(&child);
  } else if (j->is_number_float()) {
    *j = summaryNumber(j->get<double>());
  }
}

}  // namespace

ordered_json percentileSummary(std::vector<double> values) {
  ordered_json j;
  if (values.empty()) return j;
  std::sort(values.begin(), values.end());
  j["p50"] = tracker::percentileOfSorted(values, 50);
  j["p80"] = tracker::percentileOfSorted(values, 80);
  j["p95"] = tracker::percentileOfSorted(values, 95);
  j["mean"] =
      std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  return j;
}

std::string summaryFileText(ordered_json summary) {
  roundNumbers(&summary);
  return jsonFileText(summary);
}

}  // namespace canyon::cosim
