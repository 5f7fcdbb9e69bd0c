// [scenario] building_level_height_m and building_default_height_m reach the building loader:
// an OpenStreetMap footprint without a height loads only with a stated default, storeys use the
// configured storey height, and a bad value names the key and its range.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "channel/raytrace/SceneLoader.h"
#include "cosim/config/ConfigSchema.h"
#include "cosim/config/CosimConfig.h"
#include "tests/cosim/ScratchDirTest.h"

namespace canyon::cosim {
namespace {

const std::string kIni = CANYON_SOURCE_DIR "/scenarios/crossroads/default.ini";

class BuildingHeightKeys : public testing::ScratchDirTest {
 protected:
  // Two OSM footprints as polyconvert writes them: one with storeys, one with no height at all.
  std::string writePolygons() {
    const std::string path = (dir_ / "osm.poly.xml").string();
    std::ofstream(path) << R"(<additional>
  <poly id="1" type="building" shape="0,20 10,20 10,30 0,30"><param key="building:levels" value="4"/></poly>
  <poly id="2" type="building.yes" shape="20,20 30,20 30,30 20,30"><param key="building" value="yes"/></poly>
</additional>
)";
    return path;
  }
};

TEST_F(BuildingHeightKeys, TheDefaultAndTheStoreyHeightReachTheLoader) {
  const std::string poly = "scenario.buildings_file=" + writePolygons();
  // No default: the footprint without a height is an error naming it (the plausible region
  // loads the buildings while the configuration is read).
  try {
    loadCosimConfig(kIni, {poly});
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("polygon '2'"), std::string::npos) << e.what();
  }
  const CosimConfig c = loadCosimConfig(kIni, {poly, "scenario.building_default_height_m=7.5",
                                               "scenario.building_level_height_m=3.5"});
  EXPECT_DOUBLE_EQ(c.scenario.building_tags.default_height_m, 7.5);
  channel::BuildingsReport report;
  const std::vector<channel::Building> b =
      channel::loadBuildings(c.scenario.buildings_file, c.scenario.building_tags, &report);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(b[0].height_m, 14.0);  // 4 storeys of 3.5 m
  EXPECT_DOUBLE_EQ(b[1].height_m, 7.5);   // the stated default, warned
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("7.5 m assumed"), std::string::npos) << report.warnings[0];
}

TEST_F(BuildingHeightKeys, BadValuesNameTheKeyAndTheRange) {
  for (const std::string& set : {std::string("scenario.building_default_height_m=-1"),
                                 std::string("scenario.building_level_height_m=0"),
                                 std::string("scenario.building_level_height_m=11")}) {
    try {
      loadCosimConfig(kIni, {set});
      ADD_FAILURE() << set << ": expected a ConfigError";
    } catch (const ConfigError& e) {
      const std::string key = set.substr(0, set.find('='));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("["), std::string::npos) << e.what();
    }
  }
  // The shipped scenarios keep the defaults: 3 m storeys, no default height.
  const CosimConfig c = loadCosimConfig(kIni, {});
  EXPECT_DOUBLE_EQ(c.scenario.building_tags.level_height_m, 3.0);
  EXPECT_DOUBLE_EQ(c.scenario.building_tags.default_height_m, 0.0);
}

}  // namespace
}  // namespace canyon::cosim
