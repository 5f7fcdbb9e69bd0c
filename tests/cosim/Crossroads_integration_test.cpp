// The second shipped scenario, scenarios/crossroads: its route turns left at the junction and
// follows the curve, every step of the drive is inside the BS's sector, its buildings load, and
// `cosim run` runs the whole loop on it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "channel/raytrace/SceneLoader.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/config/EgoRoute.h"
#include "cosim/records/OrderedJsonFile.h"
#include "cosim/sumo/NetFile.h"
#include "driver_model/LanePolyline.h"
#include "tests/cosim/ScratchDirTest.h"
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {

const std::string kIni = CANYON_SOURCE_DIR "/scenarios/crossroads/default.ini";

double headingDeg(const Eigen::Vector2d& d) {
  return std::atan2(d.y(), d.x()) * 180.0 / std::numbers::pi;
}

class Crossroads : public testing::ScratchDirTest {};

TEST_F(Crossroads, TheRouteTurnsLeftAndFollowsTheCurveInsideTheSector) {
  const CosimConfig c = loadCosimConfig(kIni, {});
  checkEgoOnRoad(c);
  const RouteLane lane = egoRouteLane(c);
  ASSERT_GE(lane.pieces.size(), 3u);  // west arm, the junction's left turn, north arm
  EXPECT_EQ(lane.pieces.front().edge_id, "w_in");
  EXPECT_TRUE(lane.pieces[1].internal);
  EXPECT_EQ(lane.pieces.back().edge_id, "n_out");
  const driver::LanePolyline line(lane.shape_m);
  // East on the west arm, north after the turn, east again at the end of the curve.
  const auto& p = lane.shape_m;
  EXPECT_NEAR(headingDeg(p[1] - p[0]), 0.0, 1.0);
  const double s_turn = lane.pieces[1].s_end_m + 20.0;
  EXPECT_NEAR(std::remainder(line.headingAt(s_turn), 2 * std::numbers::pi) * 180 / std::numbers::pi,
              90.0, 2.0);
  EXPECT_NEAR(headingDeg(p.back() - p[p.size() - 2]), 0.0, 1.0);
  // The drive (start_s_m + speed x duration) stays in the BS's sector: azimuth within
  // sector_az_max_deg of the boresight and elevation in [el_min, el_max] (arrays at 1.6 m).
  const double s0 = *c.ego.start_s_m;
  const double s1 = s0 + c.ego.speed_kmh / 3.6 * c.run.duration_s;
  ASSERT_LT(s1, line.length());
  const Eigen::Vector3d bs = c.bs.position_world_m;
  for (double s = s0; s <= s1; s += 1.0) {
    const Eigen::Vector2d q = line.pointAt(s);
    const Eigen::Vector2d d = q - bs.head<2>();
    double off = headingDeg(d) - c.bs.boresight_az_world_rad * 180 / std::numbers::pi;
    off = std::remainder(off, 360.0);
    EXPECT_LE(std::abs(off), c.bs_sector.az_max_deg) << "s = " << s;
    const double el = std::atan2(c.ego_arrays.height_m - bs.z(), d.norm()) * 180 / std::numbers::pi;
    EXPECT_GE(el, c.bs_sector.el_min_deg) << "s = " << s;
    EXPECT_LE(el, c.bs_sector.el_max_deg) << "s = " << s;
  }
  EXPECT_GT(s1, lane.pieces[1].s_end_m + 60.0) << "the default drive must reach the curve";
}

TEST_F(Crossroads, TheNetsLanesForTheTracePlot) {
  const std::vector<NetLaneShape> lanes =
      readNetLaneShapes(CANYON_SOURCE_DIR "/scenarios/crossroads/crossroads.net.xml");
  int edge_lanes = 0;
  for (const NetLaneShape& l : lanes) {
    EXPECT_GE(l.shape_m.size(), 2u) << l.id;
    EXPECT_GT(l.width_m, 2.0) << l.id;
    EXPECT_EQ(l.internal, l.id[0] == ':') << l.id;
    if (!l.internal) ++edge_lanes;
    if (l.id == "n_out_1") {
      // The curving arm: 60 m north, a quarter circle of about 60 m radius, 100 m east.
      double length = 0;
      for (std::size_t k = 1; k < l.shape_m.size(); ++k)
        length += (l.shape_m[k] - l.shape_m[k - 1]).norm();
      EXPECT_NEAR(length, 60.0 + 0.5 * std::numbers::pi * 60.0 + 100.0, 15.0);
    }
  }
  EXPECT_EQ(edge_lanes, 16);  // eight edges of two lanes
  EXPECT_THROW(readNetLaneShapes(CANYON_SOURCE_DIR "/scenarios/crossroads/no.net.xml"),
               ConfigError);
}

TEST_F(Crossroads, BuildingsOfGlassAndConcrete) {
  const std::vector<channel::Building> b =
      channel::loadBuildings(CANYON_SOURCE_DIR "/scenarios/crossroads/crossroads.poly.xml");
  ASSERT_GE(b.size(), 4u);
  ASSERT_LE(b.size(), 8u);
  std::set<channel::MaterialId> materials;
  for (const channel::Building& x : b) {
    EXPECT_GE(x.height_m, 10.0) << x.id;
    EXPECT_LE(x.height_m, 40.0) << x.id;
    materials.insert(x.material);
  }
  EXPECT_EQ(materials, (std::set<channel::MaterialId>{channel::MaterialId::kConcrete,
                                                      channel::MaterialId::kGlass}));
}

TEST_F(Crossroads, RunsTheWholeLoop) {
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " run --config " + kIni +
                          " --set run.duration_s=0.3 --set metrics.mcrb_every_steps=0 --out " +
                          (dir_ / "run").string() + " > " + (dir_ / "log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::slurp(dir_ / "log");
  const nlohmann::ordered_json s = readJsonFile(dir_ / "run" / "summary.json");
  EXPECT_EQ(memberText(s, "end"), "completed");
  EXPECT_EQ(s.value("steps", 0), 30);
  EXPECT_GT(s.value("/position_error_m/fused/p50"_json_pointer, -1.0), 0.0);
}

}  // namespace
}  // namespace canyon::cosim
