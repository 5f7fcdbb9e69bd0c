// Routes over several edges (issue 27, item 1): an L-shaped net made by netconvert from
// .nod/.edg/.con files written here; the ego's lane joined through the junction's internal
// lane, the start's arc length, the checks that name the keys, the road prior along the route,
// and the driver following the turn in SUMO.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <string>

#include "cosim/commands/DatasetCommand.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/config/EgoRoute.h"
#include "cosim/loop/RoadPriorOfConfig.h"
#include "cosim/sumo/CoSimulation.h"
#include "cosim/sumo/NetFile.h"
#include "tests/cosim/ScratchDirTest.h"

namespace canyon::cosim {
namespace {

constexpr double kLaneWidth_m = 3.2;
constexpr double kStraight_m = 80.0;  // each arm's lane: its edge ends 20 m from the junction
constexpr double kCorner_m = 100.0;   // the junction node J at (100, 0)

class Routes : public testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    // West (0,0) -> junction (100,0) -> north (100,100): one lane each, a left turn. The edges'
    // shapes stop 20 m short of J, so the junction's internal lane is a 90 deg curve of about
    // 20 m radius that a car can drive at 40 km/h.
    write("l.nod.xml",
          "<nodes>\n"
          "  <node id=\"W\" x=\"0\" y=\"0\" type=\"priority\"/>\n"
          "  <node id=\"J\" x=\"100\" y=\"0\" type=\"priority\"/>\n"
          "  <node id=\"N\" x=\"100\" y=\"100\" type=\"priority\"/>\n"
          "</nodes>\n");
    write("l.edg.xml",
          "<edges>\n"
          "  <edge id=\"in\" from=\"W\" to=\"J\" numLanes=\"1\" speed=\"13.89\" width=\"3.2\" "
          "shape=\"0,0 80,0\"/>\n"
          "  <edge id=\"out\" from=\"J\" to=\"N\" numLanes=\"1\" speed=\"13.89\" width=\"3.2\" "
          "shape=\"100,20 100,100\"/>\n"
          "</edges>\n");
    write("l.con.xml",
          "<connections>\n  <connection from=\"in\" to=\"out\" fromLane=\"0\" toLane=\"0\"/>\n"
          "</connections>\n");
    const std::string cmd = "cd '" + dir_.string() +
                            "' && netconvert --xml-validation never --no-turnarounds true "
                            "--junctions.internal-link-detail 20 "
                            "-n l.nod.xml -e l.edg.xml -x l.con.xml -o l.net.xml > netconvert.log "
                            "2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "netconvert failed, see " << dir_;
    write("l.ini",
          "[scenario]\nnet_file = l.net.xml\nbuildings_file =\nroute = in,out\n"
          "[run]\nduration_s = 12\nwarmup_s = 0\n"
          "[traffic]\ndensity_veh_per_km_per_lane = 0\n"
          "[ego]\nlane = 0\nstart_s_m = 20\nspeed_kmh = 40\n"
          "[tracker]\nenabled = false\norientation = none\nplausible_region_m = none\n"
          "[odometry]\nenabled = false\n");
  }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::string ini() const { return (dir_ / "l.ini").string(); }
};

TEST_F(Routes, LaneJoinsTheEdgesThroughTheJunction) {
  const CosimConfig c = loadCosimConfig(ini(), {});
  const RouteLane lane = egoRouteLane(c);
  ASSERT_EQ(lane.pieces.size(), 3u);
  EXPECT_EQ(lane.pieces[0].lane_id, "in_0");
  EXPECT_TRUE(lane.pieces[1].internal);
  EXPECT_EQ(lane.pieces[1].lane_id.rfind(":J_", 0), 0u) << lane.pieces[1].lane_id;
  EXPECT_EQ(lane.pieces[2].lane_id, "out_0");
  const driver::LanePolyline line(lane.shape_m);
  // Continuous: every joint of the pieces lies on the polyline's vertices (merged), no jump
  // longer than the longest straight, and the pieces tile [0, length].
  EXPECT_EQ(lane.pieces.front().s_begin_m, 0.0);
  for (std::size_t i = 1; i < lane.pieces.size(); ++i)
    EXPECT_NEAR(lane.pieces[i].s_begin_m, lane.pieces[i - 1].s_end_m, 1e-12);
  EXPECT_NEAR(lane.pieces.back().s_end_m, line.length(), 1e-9);
  const std::vector<NetLane> in = readNetLanes(c.scenario.net_file, "in");
  const std::vector<NetLane> out = readNetLanes(c.scenario.net_file, "out");
  for (const Eigen::Vector2d& joint : {in[0].shape_m.back(), out[0].shape_m.front()})
    EXPECT_LT(std::abs(line.project(joint).lateral_m), 1e-3);
  // No kink: the heading turns by less than 45 deg at every vertex (the quarter turn is spread
  // over the internal lane's shape).
  for (int i = 0; i + 1 < line.numSegments(); ++i) {
    const auto heading = [&](int k) {
      const Eigen::Vector2d d = lane.shape_m[k + 1] - lane.shape_m[k];
      return std::atan2(d.y(), d.x());
    };
    EXPECT_LT(std::abs(driver::wrapAngle(heading(i + 1) - heading(i))), std::numbers::pi / 4)
        << "a kink at vertex " << i + 1;
  }
  // Analytic: the right-hand lanes run 80 m each, from (0, -w/2) and to (100 + w/2, 100); the
  // joined length is theirs plus the internal lane's polyline. The turn joins (80, -w/2) to
  // (100 + w/2, 20), legs of r = 20 + w/2 to the corner: longer than the quarter circle of
  // radius r inscribed in them, shorter than the two legs.
  const double half_w = 0.5 * kLaneWidth_m;
  EXPECT_LT((lane.shape_m.front() - Eigen::Vector2d(0.0, -half_w)).norm(), 1e-3);
  EXPECT_LT((lane.shape_m.back() - Eigen::Vector2d(kCorner_m + half_w, kCorner_m)).norm(), 1e-3);
  EXPECT_NEAR(lane.pieces[0].s_end_m, kStraight_m, 1e-9);
  EXPECT_NEAR(lane.pieces[2].s_end_m - lane.pieces[2].s_begin_m, kStraight_m, 1e-9);
  const driver::LanePolyline internal(readNetLanes(c.scenario.net_file, ":J_0")[0].shape_m);
  EXPECT_NEAR(line.length(), 2.0 * kStraight_m + internal.length(), 1e-9);
  const double r = kCorner_m - kStraight_m + half_w;
  EXPECT_GT(internal.length(), 0.5 * std::numbers::pi * r);
  EXPECT_LT(internal.length(), 2.0 * r);
  // It ends heading north, up to half the turn of one of its 20 chords (4.5 deg / 2).
  EXPECT_NEAR(internal.headingAt(internal.length()), std::numbers::pi / 2, 0.04);
  EXPECT_NEAR(internal.headingAt(0.0), 0.0, 0.04);
}

TEST_F(Routes, StartChecksNameTheKeys) {
  auto error = [&](const std::vector<std::string>& sets) {
    try {
      (void)loadCosimConfig(ini(), sets);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error({"ego.start_s_m=", "ego.start_x_m=20"}).find("alias valid only on a straight"),
            std::string::npos);
  EXPECT_NE(error({"ego.start_x_m=20"}).find("both given"), std::string::npos);
  EXPECT_NE(error({"ego.start_s_m="}).find("ego.start_s_m: required"), std::string::npos);
  EXPECT_NE(error({"ego.start_s_m=500"}).find("ego.start_s_m = 500: allowed [2.500, "),
            std::string::npos)
      << error({"ego.start_s_m=500"});
  const RouteLane lane = egoRouteLane(loadCosimConfig(ini(), {}));
  const double in_junction = 0.5 * (lane.pieces[1].s_begin_m + lane.pieces[1].s_end_m);
  EXPECT_NE(error({"ego.start_s_m=" + std::to_string(in_junction)}).find("inside the junction"),
            std::string::npos);
  EXPECT_NE(error({"scenario.route=out,in"}).find("no connection from lane 0 of edge 'out'"),
            std::string::npos)
      << error({"scenario.route=out,in"});
  EXPECT_NE(error({"scenario.route=in,nowhere"}).find("no edge 'nowhere'"), std::string::npos);
  EXPECT_NE(error({"bs.sector_el_min_deg=-1"}).find("bs.sector_el_min_deg = -1"), std::string::npos)
      << error({"bs.sector_el_min_deg=-1"});
}

TEST_F(Routes, DatasetStartsAlongTheRouteInTheConfiguredSector) {
  // On the L the planner's starts are arc lengths (ego.start_s_m): a 12 s run at 40 km/h
  // (the lanes' limit 50 km/h is higher: 13.89 m/s * 12 s) fits with the body and 5 m margins.
  const CosimConfig c = loadCosimConfig(ini(), {});
  const StartRange range = egoStartRange(c);
  const double length_m = driver::LanePolyline(egoRouteLane(c).shape_m).length();
  EXPECT_EQ(range.key, "ego.start_s_m");
  EXPECT_NEAR(range.min_x_m, 2.5 + 5.0, 1e-9);
  EXPECT_NEAR(range.max_x_m, length_m - 2.5 - 13.89 * 12.0 - 5.0, 1e-6);
  // A BS at the corner's outside facing the junction, its sector narrowed to +-30 deg: every
  // 0.1 m of each covered run is inside, and the covered starts are a part of the range.
  const std::vector<std::string> bs = {"bs.x_m=130", "bs.y_m=-30", "bs.boresight_az_deg=135",
                                       "run.duration_s=4"};
  std::vector<std::string> narrow = bs;
  narrow.push_back("bs.sector_az_max_deg=30");
  const CosimConfig wide_c = loadCosimConfig(ini(), bs), narrow_c = loadCosimConfig(ini(), narrow);
  const StartRange wide = egoCoveredStartRange(wide_c), cut = egoCoveredStartRange(narrow_c);
  EXPECT_EQ(cut.key, "ego.start_s_m");
  EXPECT_GE(cut.min_x_m, wide.min_x_m);
  EXPECT_LE(cut.max_x_m, wide.max_x_m);
  EXPECT_LT(cut.max_x_m - cut.min_x_m, wide.max_x_m - wide.min_x_m - 1.0);
  const driver::LanePolyline line(egoRouteLane(narrow_c).shape_m);
  const double travel_m = 13.89 * 4.0;
  for (const double s0 : {cut.min_x_m, cut.max_x_m})
    for (double s = s0; s <= s0 + travel_m; s += 0.5) {
      const Eigen::Vector2d d = line.pointAt(s) - Eigen::Vector2d(130.0, -30.0);
      const double az = driver::wrapAngle(std::atan2(d.y(), d.x()) - 0.75 * std::numbers::pi);
      EXPECT_LE(std::abs(az), 30.0 * std::numbers::pi / 180.0 + 1e-9) << "s = " << s;
    }
}

TEST_F(Routes, RoadPriorIsTheRouteTangent) {
  const RoadPriorOfConfig road = roadPriorOf(loadCosimConfig(ini(), {}));
  EXPECT_LT((road.route_start_m - Eigen::Vector2d(0.0, -1.6)).norm(), 1e-3);
  EXPECT_NEAR(road.heading_at(Eigen::Vector2d(50.0, -1.0)), 0.0, 1e-9);
  EXPECT_NEAR(road.heading_at(Eigen::Vector2d(102.0, 60.0)), std::numbers::pi / 2, 1e-9);
}

TEST_F(Routes, EgoFollowsTheTurn) {
  const CosimConfig config = loadCosimConfig(ini(), {});
  CoSimulation sim(config, makeTrafficBackend(config.sumo.backend));
  sim.start();
  std::vector<EgoStepState> steps;
  do steps.push_back(sim.current());
  while (sim.advance());
  EXPECT_EQ(sim.end(), RunEnd::kCompleted) << sim.endMessage();
  ASSERT_GT(steps.size(), 1000u);
  const driver::LanePolyline& lane = sim.egoLane();
  EXPECT_NEAR(lane.project(steps.front().pose.position_m).s_m, 20.0, 0.1);
  for (const EgoStepState& s : steps) ASSERT_LT(std::abs(s.lateral_offset_m), 0.5) << s.step;
  // Through the corner onto the northern arm, heading north.
  const EgoStepState& last = steps.back();
  EXPECT_GT(last.pose.position_m.y(), 20.0);
  EXPECT_NEAR(last.pose.position_m.x(), kCorner_m + 0.5 * kLaneWidth_m, 0.5);
  EXPECT_NEAR(driver::wrapAngle(last.pose.heading_rad - std::numbers::pi / 2), 0.0, 0.05);
}

}  // namespace
}  // namespace canyon::cosim
