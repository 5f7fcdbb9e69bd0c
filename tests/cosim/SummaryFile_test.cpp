// SummaryFile: summary.json's percentile blocks and its text (key order, six significant digits,
// whole numbers as integers, null for NaN).
#include "cosim/records/SummaryFile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cosim/records/OrderedJsonFile.h"

namespace canyon::cosim {
namespace {

using nlohmann::ordered_json;

TEST(SummaryFile, PercentileSummaryHasP50P80P95AndTheMeanInThatOrder) {
  const ordered_json j = percentileSummary({0.3, 0.1, 0.2});
  ASSERT_TRUE(j.is_object());
  ASSERT_EQ(j.size(), 4u);
  auto it = j.begin();
  for (const char* key : {"p50", "p80", "p95", "mean"}) EXPECT_EQ((it++).key(), key);
  EXPECT_NEAR(j.at("p50").get<double>(), 0.2, 1e-12);
  EXPECT_NEAR(j.at("mean").get<double>(), 0.2, 1e-12);
  EXPECT_GE(j.at("p95").get<double>(), j.at("p80").get<double>());
}

TEST(SummaryFile, PercentileSummaryOfNothingIsNull) {
  // As summary.json has always had it ("weak_paths": null in the schema test).
  EXPECT_TRUE(percentileSummary({}).is_null());
}

TEST(SummaryFile, TextKeepsKeyOrderAndTheSixDigitNumberStyle) {
  ordered_json j;
  j["steps"] = 250;
  j["end"] = "completed";
  j["position_error_m"]["wls"]["p50"] = 0.1234567891;
  j["position_error_m"]["wls"]["mean"] = 2.0;
  j["nan"] = std::nan("");
  j["small"] = 1.23456789e-5;
  j["almost_one"] = 0.99999999;
  j["quote"] = "a \"b\"\n";
  j["empty"] = percentileSummary({});
  EXPECT_EQ(summaryFileText(j), R"({
  "steps": 250,
  "end": "completed",
  "position_error_m": {
    "wls": {
      "p50": 0.123457,
      "mean": 2
    }
  },
  "nan": null,
  "small": 1.23457e-05,
  "almost_one": 1,
  "quote": "a \"b\"\n",
  "empty": null
}
)");
}

TEST(SummaryFile, TextReadsBackToTheRoundedValues) {
  ordered_json j;
  j["p50"] = 0.1234567891;
  j["p95"] = 0.2442691234;  // nlohmann writes 0.24426899999999999: the same double
  j["steps"] = 7;
  const ordered_json back = parseJson(summaryFileText(j), "summary");
  EXPECT_EQ(back.at("p50").get<double>(), 0.123457);
  EXPECT_EQ(back.at("p95").get<double>(), 0.244269);
  EXPECT_TRUE(back.at("steps").is_number_integer());
  EXPECT_EQ(back.at("steps").get<int>(), 7);
}

}  // namespace
}  // namespace canyon::cosim
