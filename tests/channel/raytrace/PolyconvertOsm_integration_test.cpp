// SUMO's polyconvert on a hand-made OpenStreetMap file, and our loader on its output as it is:
// heights from tags with units and from storeys, materials, non-buildings and courtyards.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "channel/raytrace/SceneLoader.h"

namespace canyon::channel {
namespace {

namespace fs = std::filesystem;

TEST(PolyconvertOsm, LoaderReadsPolyconvertsOutput) {
  const fs::path dir = fs::temp_directory_path() / ("canyon_osm_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  struct RemoveAtExit {
    fs::path p;
    ~RemoveAtExit() { fs::remove_all(p); }
  } cleanup{dir};
  const fs::path out = dir / "blocks.poly.xml";
  // Without SUMO_HOME polyconvert uses its built-in type maps; Debian's sumo package does not
  // ship the data/typemap files that SUMO_HOME would point it to.
  const std::string cmd = "env -u SUMO_HOME polyconvert --osm-files " CANYON_SOURCE_DIR
                          "/tests/channel/data/osm_blocks.osm --all-attributes --proj.utm "
                          "--xml-validation never -o " +
                          out.string() + " > " + (dir / "log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "polyconvert failed (see " << dir / "log"
                                         << ")";
  BuildingsReport report;
  const std::vector<Building> b = loadBuildings(out.string(), {}, &report);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0].id, "100");
  EXPECT_DOUBLE_EQ(b[0].height_m, 12.0);  // "12 m"
  EXPECT_EQ(b[0].material, MaterialId::kGlass);
  EXPECT_DOUBLE_EQ(b[1].height_m, 15.0);  // 5 storeys
  EXPECT_EQ(b[2].id, "110");              // the multipolygon's outer ring
  EXPECT_DOUBLE_EQ(b[2].height_m, 20.0);
  EXPECT_EQ(b[2].material, MaterialId::kBrick);
  // The footprints are UTM metres: the first block is about 74 x 56 m (0.001 deg x 0.0005 deg).
  const Eigen::Vector2d d = b[0].footprint_world_m[1] - b[0].footprint_world_m[0];
  EXPECT_NEAR(d.norm(), 74.6, 1.0);
  ASSERT_EQ(report.skipped.size(), 2u);
  EXPECT_EQ(report.skipped[0], "102 (type landuse)");
  EXPECT_EQ(report.skipped[1], "111 (courtyard of 110)");
  // The scene extrudes them: ground + 3 x (walls + roof).
  Scene scene;
  for (Building& building : std::vector<Building>(b)) scene.addBuilding(std::move(building));
  EXPECT_EQ(scene.buildings().size(), 3u);
}

}  // namespace
}  // namespace canyon::channel
