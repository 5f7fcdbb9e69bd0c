// JsonValue: round-trips the sweep files and names the place of a syntax error. (Reading
// summary.json: SummaryFile_test, SummarySchema_test.)
#include "cosim/records/JsonValue.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace canyon::cosim {
namespace {

TEST(JsonValue, RoundTripsArraysObjectsAndNumbers) {
  JsonValue root = JsonValue::object();
  root.set("format", "cosim-jobs");
  JsonValue list = JsonValue::array();
  for (double d : {0.2, 60.0, 1e-6, -3.5}) list.push(d);
  root.set("values", list);
  JsonValue job = JsonValue::object();
  job.set("args", JsonValue::array()).push("run");
  job.set("ok", true);
  root.set("jobs", JsonValue::array()).push(job);
  root.set("empty", JsonValue::object());
  for (int indent : {0, 2}) {
    const std::string text = root.dump(indent);
    const JsonValue back = JsonValue::parse(text, "x");
    EXPECT_EQ(back.dump(indent), text);
    ASSERT_EQ(back.get("values")->items().size(), 4u);
    EXPECT_EQ(back.get("values")->items()[0].number(), 0.2);  // shortest round-trip text
    EXPECT_EQ(back.get("values")->items()[2].number(), 1e-6);
    EXPECT_TRUE(back.get("jobs")->items()[0].get("ok")->boolean());
    EXPECT_TRUE(back.get("empty")->isObject());
  }
  EXPECT_EQ(formatNumber(0.2), "0.2");
  EXPECT_EQ(formatNumber(60.0), "60");
}

TEST(JsonValue, SyntaxErrorsNameTheSourceLineAndColumn) {
  for (const char* bad : {"{\"a\": 1,\n \"b\": }", "[1, 2", "{\"a\" 1}", "tru", "{} x",
                          "\"unterminated", "{\"a\": 01x}"}) {
    try {
      JsonValue::parse(bad, "file.json");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("file.json:", 0), 0u) << e.what();
    }
  }
  try {
    JsonValue::parse("{\"a\": 1,\n \"b\": }", "f");
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("f:2:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(JsonValue::readFile("/nonexistent/summary.json"), std::runtime_error);
}

}  // namespace
}  // namespace canyon::cosim
