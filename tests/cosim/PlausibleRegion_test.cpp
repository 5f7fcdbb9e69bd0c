// The receiver's plausible region comes from the scenario's map: the canyon's net and buildings
// give their bounding box plus the margin, the written config carries the numbers, and a bad
// value names the key.
#include "cosim/config/PlausibleRegion.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cosim/config/ConfigSchema.h"
#include "cosim/config/CosimConfig.h"

namespace canyon::cosim {
namespace {

const std::string kDefaultIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";

TEST(PlausibleRegion, TheCanyonsNetAndBuildingsGiveTheirBoxPlusTheMargin) {
  const CosimConfig c = loadCosimConfig(kDefaultIni, {});
  const tracker::PlausibleRegion r = scenarioPlausibleRegion(c.scenario, 0.0);
  // canyon.net.xml: lanes x in [-13, 231], y in [-12.25, -1.75]; canyon.poly.xml: buildings
  // x in [-13, 231], y in [-80, 60].
  EXPECT_DOUBLE_EQ(r.min_m.x(), -13.0);
  EXPECT_DOUBLE_EQ(r.max_m.x(), 231.0);
  EXPECT_DOUBLE_EQ(r.min_m.y(), -80.0);
  EXPECT_DOUBLE_EQ(r.max_m.y(), 60.0);
  const tracker::PlausibleRegion m = scenarioPlausibleRegion(c.scenario);
  EXPECT_DOUBLE_EQ(m.min_m.x(), -13.0 - kPlausibleRegionMarginM);
  EXPECT_DOUBLE_EQ(m.max_m.y(), 60.0 + kPlausibleRegionMarginM);
  // loadCosimConfig resolved "auto" to these numbers.
  EXPECT_EQ(c.tracker.plausible_region_m, "-23,-90,241,70");
  const tracker::PlausibleRegion read = plausibleRegionOf(c);
  EXPECT_EQ(read.min_m, m.min_m);
  EXPECT_EQ(read.max_m, m.max_m);
}

TEST(PlausibleRegion, AnExplicitBoxWinsAndBadValuesNameTheKey) {
  const CosimConfig c = loadCosimConfig(kDefaultIni, {"tracker.plausible_region_m=0,-50,200,50"});
  EXPECT_EQ(c.tracker.plausible_region_m, "0,-50,200,50");
  EXPECT_DOUBLE_EQ(plausibleRegionOf(c).max_m.x(), 200.0);
  // "none": the whole plane.
  const tracker::PlausibleRegion none = plausibleRegionOf("none", c.scenario);
  EXPECT_TRUE(none.contains(Eigen::Vector2d(1e9, -1e9)));
  EXPECT_EQ(
      loadCosimConfig(kDefaultIni, {"tracker.plausible_region_m=none"}).tracker.plausible_region_m,
      "none");
  for (const char* bad : {"0,0,0,10", "1,2,3", "a,b,c,d", "0,0,10,10,5", "0,0,inf,10"}) {
    try {
      loadCosimConfig(kDefaultIni, {std::string("tracker.plausible_region_m=") + bad});
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("tracker.plausible_region_m"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("XMIN,YMIN,XMAX,YMAX"), std::string::npos);
    }
  }
}

TEST(PlausibleRegion, AnUnreadableNetNamesTheFile) {
  ScenarioFiles files;
  files.net_file = "/nonexistent/canyon.net.xml";
  try {
    scenarioPlausibleRegion(files);
    ADD_FAILURE() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/canyon.net.xml"), std::string::npos);
  }
}

}  // namespace
}  // namespace canyon::cosim
