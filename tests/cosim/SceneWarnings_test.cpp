// The scene loader's warnings for the user: grouped by reason once a reason repeats.
#include "cosim/commands/SceneWarnings.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

namespace canyon::cosim {
namespace {

std::string noHeight(int i) {
  return "polygon 'b" + std::to_string(i) + "' (line " + std::to_string(10 + i) +
         "): no height, building:height or building:levels; 10 m assumed";
}

TEST(SceneWarnings, ARepeatedReasonIsOneLineWithItsCountAndExamples) {
  channel::BuildingsReport report;
  for (int i = 0; i < 200; ++i) report.warnings.push_back(noHeight(i));
  report.warnings.push_back(
      "polygon 'x' (line 3): building:material='adobe' has no ITU-R P.2040 class here; "
      "concrete assumed");
  const std::vector<std::string> lines = groupedSceneWarnings(report);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0],
            "200 polygons (e.g. 'b0' (line 10), 'b1' (line 11), 'b2' (line 12)): no height, "
            "building:height or building:levels; 10 m assumed");
  EXPECT_EQ(lines[1], report.warnings.back());  // a single one stays as written
}

TEST(SceneWarnings, FewWarningsStayAsWrittenInTheirOrder) {
  channel::BuildingsReport report;
  report.warnings = {noHeight(0), "a warning of another form", noHeight(1), noHeight(2)};
  EXPECT_EQ(groupedSceneWarnings(report),
            (std::vector<std::string>{noHeight(0), noHeight(1), noHeight(2),
                                      "a warning of another form"}));
  std::ostringstream out;
  printSceneWarnings(out, "cosim run", "town.poly.xml", report);
  EXPECT_EQ(out.str().rfind("cosim run: town.poly.xml: " + noHeight(0) + "\n", 0), 0u) << out.str();
  EXPECT_TRUE(groupedSceneWarnings(channel::BuildingsReport{}).empty());
}

}  // namespace
}  // namespace canyon::cosim
