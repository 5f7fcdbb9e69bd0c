// OrderedJsonFile: the layout of the JSON files cosim writes (job lists, failure records,
// sweep.json), reading them back, and errors that name the file and the place.
#include "cosim/records/OrderedJsonFile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace canyon::cosim {
namespace {

using nlohmann::ordered_json;

TEST(OrderedJsonFile, KeepsInsertionOrderTwoSpaceIndentAndAFinalNewline) {
  ordered_json j;
  j["format"] = "cosim-jobs";
  j["version"] = 1;
  j["axes"] = ordered_json::array();
  j["counts"]["jobs"] = 2;
  j["counts"]["done"] = 1;
  j["empty"] = ordered_json::object();
  EXPECT_EQ(jsonFileText(j), R"({
  "format": "cosim-jobs",
  "version": 1,
  "axes": [],
  "counts": {
    "jobs": 2,
    "done": 1
  },
  "empty": {}
}
)");
}

TEST(OrderedJsonFile, NumbersRoundTripNonFiniteIsNullIntegersStayIntegers) {
  ordered_json j;
  j["seconds"] = 0.2;
  j["tiny"] = 1e-6;
  j["exit_code"] = 1;
  j["nan"] = std::nan("");
  j["inf"] = HUGE_VAL;
  const std::string text = jsonFileText(j);
  EXPECT_NE(text.find("\"seconds\": 0.2,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"tiny\": 1e-06,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"exit_code\": 1,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"nan\": null,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"inf\": null\n"), std::string::npos) << text;
  const ordered_json back = parseJson(text, "x");
  EXPECT_EQ(back.at("seconds").get<double>(), 0.2);
  EXPECT_EQ(back.at("tiny").get<double>(), 1e-6);
  EXPECT_TRUE(back.at("nan").is_null());
}

TEST(OrderedJsonFile, BytesThatAreNotUtf8DoNotStopTheWriter) {
  // A message or a path may carry any bytes; the file is still written (U+FFFD in their place).
  const ordered_json j = {{"message", std::string("bad \xff byte")}};
  EXPECT_EQ(jsonFileText(j), "{\n  \"message\": \"bad \xef\xbf\xbd byte\"\n}\n");
}

TEST(OrderedJsonFile, MemberAndMemberTextTolerateMissingAndOtherTypes) {
  const ordered_json j = parseJson(R"({"id": "v30", "n": 3, "none": null})", "x");
  ASSERT_NE(member(j, "n"), nullptr);
  EXPECT_EQ(member(j, "n")->get<int>(), 3);
  EXPECT_EQ(member(j, "absent"), nullptr);
  EXPECT_EQ(member(ordered_json(5), "n"), nullptr) << "not an object";
  EXPECT_EQ(memberText(j, "id"), "v30");
  EXPECT_EQ(memberText(j, "n"), "");
  EXPECT_EQ(memberText(j, "none"), "");
  EXPECT_EQ(memberText(j, "absent"), "");
}

TEST(OrderedJsonFile, SyntaxErrorsNameTheSourceLineAndColumn) {
  for (const char* bad : {"{\"a\": 1,\n \"b\": }", "[1, 2", "{\"a\" 1}", "tru", "{} x",
                          "\"unterminated", "{\"a\": 01x}", ""}) {
    try {
      (void)parseJson(bad, "file.json");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("file.json:", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(": invalid JSON: "), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find("json.exception"), std::string::npos)
          << "nlohmann's prefix is left out: " << e.what();
    }
  }
  try {
    (void)parseJson("{\"a\": 1,\n \"b\": }", "f");
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("f:2:7: invalid JSON: ", 0), 0u) << e.what();
  }
  try {
    (void)parseJson("[1, 2", "f");
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("f:1:6: invalid JSON: ", 0), 0u) << e.what();
  }
}

TEST(OrderedJsonFile, AFileThatCannotBeOpenedIsNamed) {
  try {
    (void)readJsonFile("/nonexistent/summary.json");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/summary.json: cannot open");
  }
}

}  // namespace
}  // namespace canyon::cosim
