#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

// summary.json (`cosim run`, `cosim import`, `cosim evaluate-nets`): its percentile blocks and the
// text of the file.
namespace canyon::cosim {

/// Percentiles 50/80/95 and the mean of `values` (tracker/common/Statistics.h's percentile) as a
/// JSON object; null when there are no values (the schema allows null for such a block).
nlohmann::ordered_json percentileSummary(std::vector<double> values);

/// The text of summary.json: numbers to six significant digits, whole numbers as integers, NaN
/// and infinities as null; the layout of jsonFileText (OrderedJsonFile.h).
std::string summaryFileText(nlohmann::ordered_json summary);

}  // namespace canyon::cosim
