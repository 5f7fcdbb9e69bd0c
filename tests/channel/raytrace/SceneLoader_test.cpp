// Loading the static scene from SUMO polygon files, and the errors for bad ones.
#include "channel/raytrace/SceneLoader.h"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace canyon::channel {
namespace {

const std::string kData = std::string(CANYON_SOURCE_DIR) + "/tests/channel/data/";

// The message of the runtime_error thrown by loading `path`.
std::string loadError(const std::string& path) {
  try {
    loadBuildings(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << path;
  return "";
}

TEST(SceneLoader, LoadsTheCanyon) {
  const std::string path =
      std::string(CANYON_SOURCE_DIR) + "/scenarios/urban_canyon/canyon.poly.xml";
  const std::vector<Building> b = loadBuildings(path);
  ASSERT_EQ(b.size(), 9u);
  EXPECT_EQ(b[0].id, "south_0");
  EXPECT_DOUBLE_EQ(b[0].height_m, 22.0);
  EXPECT_EQ(b[0].material, MaterialId::kConcrete);
  EXPECT_EQ(b[1].material, MaterialId::kGlass);
  EXPECT_EQ(b[2].footprint_world_m.size(), 4u);
  EXPECT_DOUBLE_EQ(b[2].height_m, 56.0);
  const Scene scene = loadScene(path);
  EXPECT_EQ(scene.buildings().size(), 9u);
  // Ground + 9 x (4 walls + roof).
  EXPECT_EQ(scene.faces().size(), 1u + 9u * 5u);
}

TEST(SceneLoader, ClosedRingsWindingsAndAliases) {
  const std::vector<Building> b = loadBuildings(kData + "windings.poly.xml");
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0].footprint_world_m.size(), 4u);  // closing repeat dropped
  EXPECT_EQ(b[1].footprint_world_m.size(), 4u);
  EXPECT_EQ(b[2].footprint_world_m.size(), 6u);
  EXPECT_EQ(b[2].material, MaterialId::kMediumDryGround);
  EXPECT_DOUBLE_EQ(b[2].height_m, 10.5);
}

TEST(SceneLoader, MissingFile) {
  const std::string msg = loadError(kData + "no_such_file.poly.xml");
  EXPECT_NE(msg.find("no_such_file.poly.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
}

TEST(SceneLoader, MalformedXml) {
  const std::string msg = loadError(kData + "bad_malformed.poly.xml");
  EXPECT_NE(msg.find("bad_malformed.poly.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("malformed XML"), std::string::npos) << msg;
}

TEST(SceneLoader, MissingHeightNamesThePolygon) {
  const std::string msg = loadError(kData + "bad_missing_height.poly.xml");
  EXPECT_NE(msg.find("bad_missing_height.poly.xml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'tower_1'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("height"), std::string::npos) << msg;
  EXPECT_NE(msg.find("> 0"), std::string::npos) << msg;
}

TEST(SceneLoader, NegativeHeight) {
  const std::string msg = loadError(kData + "bad_negative_height.poly.xml");
  EXPECT_NE(msg.find("'sunken'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("-3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("> 0"), std::string::npos) << msg;
}

TEST(SceneLoader, UnknownMaterialListsTheAllowedOnes) {
  const std::string msg = loadError(kData + "bad_material.poly.xml");
  EXPECT_NE(msg.find("'shiny'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unobtainium"), std::string::npos) << msg;
  EXPECT_NE(msg.find("concrete"), std::string::npos) << msg;
  EXPECT_NE(msg.find("medium_dry_ground"), std::string::npos) << msg;
}

TEST(SceneLoader, TooFewPoints) {
  const std::string msg = loadError(kData + "bad_two_points.poly.xml");
  EXPECT_NE(msg.find("'sliver'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("3 distinct points"), std::string::npos) << msg;
}

TEST(SceneLoader, NotNumbers) {
  const std::string msg = loadError(kData + "bad_not_numbers.poly.xml");
  EXPECT_NE(msg.find("'typo'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1O,10"), std::string::npos) << msg;
  EXPECT_NE(msg.find("x,y"), std::string::npos) << msg;
}

TEST(SceneLoader, SelfIntersecting) {
  const std::string msg = loadError(kData + "bad_self_intersecting.poly.xml");
  EXPECT_NE(msg.find("'bowtie'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("simple polygon"), std::string::npos) << msg;
}

TEST(SceneLoader, InlineTextErrors) {
  EXPECT_THROW(parseBuildingsXml("<additional><poly shape=\"0,0 1,0 1,1\"/></additional>", "x"),
               std::runtime_error);  // no id
  EXPECT_THROW(parseBuildingsXml("<additional><poly id=\"a\"><param key=\"height\" "
                                 "value=\"3\"/></poly></additional>",
                                 "x"),
               std::runtime_error);  // no shape
  EXPECT_THROW(
      parseBuildingsXml("<additional><poly id=\"a\" shape=\"0,0 1,0 1,1\"><param "
                        "key=\"height\" value=\"3\"/></poly><poly id=\"a\" shape=\"0,0 "
                        "1,0 1,1\"><param key=\"height\" value=\"3\"/></poly></additional>",
                        "x"),
      std::runtime_error);  // duplicate id
  EXPECT_THROW(parseBuildingsXml("<additional><poly id=\"a\" shape=\"0,0 1,0 1,1\"><param "
                                 "key=\"height\" value=\"nan\"/></poly></additional>",
                                 "x"),
               std::runtime_error);
  EXPECT_EQ(parseBuildingsXml("<additional/>", "x").size(), 0u);
}

// Diffuse-scattering parameters per polygon: read, defaulted from the material, validated.
std::string polyWith(const std::string& params) {
  return "<additional><poly id=\"tower\" shape=\"0,0 1,0 1,1\"><param key=\"height\" "
         "value=\"3\"/>" +
         params + "</poly></additional>";
}

std::string parseError(const std::string& xml) {
  try {
    parseBuildingsXml(xml, "town.poly.xml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << xml;
  return "";
}

TEST(SceneLoader, ScatteringParametersOverrideTheMaterialDefaults) {
  const std::vector<Building> none = parseBuildingsXml(polyWith(""), "x");
  ASSERT_EQ(none.size(), 1u);
  EXPECT_FALSE(none[0].scattering.has_value());
  const std::vector<Building> some = parseBuildingsXml(
      polyWith("<param key=\"scattering_s\" value=\"0.25\"/><param key=\"material\" "
               "value=\"glass\"/><param key=\"scattering_lambda\" value=\"0.7\"/><param "
               "key=\"scattering_alpha_i\" value=\"2\"/>"),
      "x");
  ASSERT_TRUE(some[0].scattering.has_value());
  EXPECT_EQ(some[0].scattering->s, 0.25);
  EXPECT_EQ(some[0].scattering->lambda, 0.7);
  EXPECT_EQ(some[0].scattering->alpha_i, 2);
  // Not given: the material's default (glass), whatever the order of the params.
  EXPECT_EQ(some[0].scattering->alpha_r, defaultScattering(MaterialId::kGlass).alpha_r);
}

TEST(SceneLoader, ScatteringParameterErrorsNameFilePolygonKeyAndRange) {
  struct Case {
    std::string param, value, range;
  } cases[] = {{"scattering_s", "1.2", "[0, 1]"},
               {"scattering_s", "rough", "[0, 1]"},
               {"scattering_lambda", "-0.5", "[0, 1]"},
               {"scattering_alpha_r", "2.5", "integer in [0, 20]"},
               {"scattering_alpha_i", "21", "integer in [0, 20]"}};
  for (const Case& c : cases) {
    const std::string msg =
        parseError(polyWith("<param key=\"" + c.param + "\" value=\"" + c.value + "\"/>"));
    EXPECT_NE(msg.find("town.poly.xml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'tower'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.param + "='" + c.value + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.range), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace canyon::channel

namespace canyon::channel {
namespace {

// polyconvert's output for OpenStreetMap: types, OSM tags as params, courtyards as polygons.
const char* kOsmLike = R"(<additional>
  <location netOffset="0.00,0.00"/>
  <poly id="100" type="building" shape="0,0 40,0 40,30 0,30 0,0">
    <param key="building" value="yes"/><param key="height" value="12 m"/>
    <param key="building:material" value="glass"/></poly>
  <poly id="101" type="building" shape="50,0 90,0 90,30 50,30">
    <param key="building" value="apartments"/><param key="building:levels" value="5"/></poly>
  <poly id="102" type="landuse" shape="0,40 30,40 30,60"><param key="landuse" value="grass"/></poly>
  <poly id="200" type="building" shape="100,0 160,0 160,40 100,40">
    <param key="building" value="yes"/><param key="height" value="72 ft"/>
    <param key="type" value="multipolygon"/><param key="building:material" value="adobe"/></poly>
  <poly id="201" type="building" shape="110,10 150,10 150,30 110,30">
    <param key="building" value="yes"/><param key="height" value="72 ft"/>
    <param key="type" value="multipolygon"/></poly>
</additional>)";

TEST(SceneLoader, ReadsPolyconvertOsmOutput) {
  BuildingsReport report;
  const std::vector<Building> b = parseBuildingsXml(kOsmLike, "osm.poly.xml", {}, &report);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0].id, "100");
  EXPECT_DOUBLE_EQ(b[0].height_m, 12.0);
  EXPECT_EQ(b[0].material, MaterialId::kGlass);
  EXPECT_EQ(b[1].id, "101");
  EXPECT_DOUBLE_EQ(b[1].height_m, 15.0);  // 5 storeys of 3 m
  EXPECT_EQ(b[1].material, MaterialId::kConcrete);
  EXPECT_EQ(b[2].id, "200");
  EXPECT_DOUBLE_EQ(b[2].height_m, 72 * 0.3048);
  EXPECT_EQ(b[2].material, MaterialId::kConcrete);  // adobe: no class, concrete assumed
  ASSERT_EQ(report.skipped.size(), 2u);
  EXPECT_EQ(report.skipped[0], "102 (type landuse)");
  EXPECT_EQ(report.skipped[1], "201 (courtyard of 200)");
  std::string all;
  for (const std::string& w : report.warnings) all += w + "\n";
  EXPECT_NE(all.find("'200'"), std::string::npos) << all;
  EXPECT_NE(all.find("adobe"), std::string::npos) << all;
  EXPECT_NE(all.find("courtyard"), std::string::npos) << all;
}

TEST(SceneLoader, StoreyHeightAndDefaultHeightAreOptions) {
  const std::string no_height = R"(<additional><poly id="a" type="building" shape="0,0 1,0 1,1">
      <param key="building" value="yes"/></poly>
    <poly id="b" type="building" shape="5,0 6,0 6,1"><param key="building:levels" value="4"/>
    </poly></additional>)";
  try {
    parseBuildingsXml(no_height, "x.poly.xml");
    ADD_FAILURE() << "a footprint without any height was accepted";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("x.poly.xml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'a'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("building:levels"), std::string::npos) << msg;
  }
  BuildingTagOptions o;
  o.level_height_m = 3.5;
  o.default_height_m = 9.0;
  BuildingsReport report;
  const std::vector<Building> b = parseBuildingsXml(no_height, "x.poly.xml", o, &report);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(b[0].height_m, 9.0);
  EXPECT_DOUBLE_EQ(b[1].height_m, 14.0);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("9 m assumed"), std::string::npos) << report.warnings[0];
  o.level_height_m = -1.0;
  EXPECT_THROW(parseBuildingsXml(no_height, "x.poly.xml", o), std::invalid_argument);
}

TEST(SceneLoader, BadOsmTagsNameFilePolygonAndTag) {
  for (const auto& [param, tag] : std::vector<std::pair<std::string, std::string>>{
           {R"(<param key="height" value="tall"/>)", "height"},
           {R"(<param key="building:height" value="-3 m"/>)", "building:height"},
           {R"(<param key="building:levels" value="five"/>)", "building:levels"}}) {
    const std::string xml = R"(<additional><poly id="p7" type="building" shape="0,0 1,0 1,1">)" +
                            param + "</poly></additional>";
    try {
      parseBuildingsXml(xml, "city.poly.xml");
      ADD_FAILURE() << param << " was accepted";
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("city.poly.xml"), std::string::npos) << msg;
      EXPECT_NE(msg.find("'p7'"), std::string::npos) << msg;
      EXPECT_NE(msg.find(tag + "="), std::string::npos) << msg;
    }
  }
}

}  // namespace
}  // namespace canyon::channel
