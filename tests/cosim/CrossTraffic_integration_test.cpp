// traffic.cross_routes: vehicles on the crossroads' other arms, at the configured density, on
// lanes that drive their routes, through the junction under its traffic lights, reproducibly,
// and without changing the ego route's own traffic.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "cosim/config/ConfigSchema.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/sumo/CoSimulation.h"
#include "cosim/sumo/CrossTraffic.h"

namespace canyon::cosim {
namespace {

const std::string kIni = CANYON_SOURCE_DIR "/scenarios/crossroads/default.ini";
const std::string kNet = CANYON_SOURCE_DIR "/scenarios/crossroads/crossroads.net.xml";

std::string thrownBy(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(CrossTraffic, ParsesRoutesAndRefusesEmptyOnes) {
  EXPECT_TRUE(parseCrossRoutes("").empty());
  EXPECT_TRUE(parseCrossRoutes("  ").empty());
  const auto routes = parseCrossRoutes("n_in s_out,  e_in w_out");
  ASSERT_EQ(routes.size(), 2u);
  EXPECT_EQ(routes[0], (std::vector<std::string>{"n_in", "s_out"}));
  EXPECT_EQ(routes[1], (std::vector<std::string>{"e_in", "w_out"}));
  for (const char* bad : {"n_in s_out,,e_in w_out", "n_in s_out,", ", n_in s_out"}) {
    const std::string why = thrownBy([&] { parseCrossRoutes(bad); });
    EXPECT_NE(why.find("traffic.cross_routes"), std::string::npos) << bad << ": " << why;
  }
}

TEST(CrossTraffic, LanesThatDriveEachRouteFromTheNetsConnections) {
  // crossroads.net.xml: from e_in, lanes 0 and 1 go straight on to w_out, lane 1 turns left
  // onto s_out, lane 0 right onto n_out.
  // On the ego's first edge w_in, lane 1 drives the ego's route w_in n_out (its own traffic's
  // lane); lane 0 goes straight on to e_out (as lane 1 does) and turns right onto s_out.
  const std::vector<std::string> ego = {"w_in", "n_out"};
  const auto lanes = crossRouteLanes(
      kNet, parseCrossRoutes("e_in w_out, e_in s_out, e_in n_out, s_in n_out, w_in e_out"), ego);
  ASSERT_EQ(lanes.size(), 5u);
  EXPECT_EQ(lanes[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(lanes[1], (std::vector<int>{1}));
  EXPECT_EQ(lanes[2], (std::vector<int>{0}));
  EXPECT_EQ(lanes[3], (std::vector<int>{0, 1}));
  EXPECT_EQ(lanes[4], (std::vector<int>{0}));
  EXPECT_EQ(lanesDrivingRoute(kNet, ego, "scenario.route"), (std::vector<int>{1}));
  // Refused, each naming the key and the route: an unknown edge, a route no connection
  // drives (e_in leads into the junction, not to n_in), and the ego's own route, whose lane
  // its own traffic fills.
  for (const std::string bad : {"e_in nowhere", "e_in n_in", "w_in n_out", "nowhere w_out"}) {
    const std::string why = thrownBy([&] { crossRouteLanes(kNet, parseCrossRoutes(bad), ego); });
    EXPECT_NE(why.find("traffic.cross_routes: route '" + bad + "'"), std::string::npos)
        << bad << ": " << why;
  }
  // The configuration check reads the key with the file's name.
  const std::string why = thrownBy([&] {
    loadCosimConfig(kIni, {"traffic.cross_routes=e_in n_in", "run.duration_s=1"});
  });
  EXPECT_NE(why.find("default.ini"), std::string::npos) << why;
  EXPECT_NE(why.find("traffic.cross_routes"), std::string::npos) << why;
}

struct Trace {
  std::set<std::string> first_edges_entered;  ///< edges where crossing vehicles were first seen
  /// Crossing vehicles seen within 10 m of the junction centre, by the arm they came from.
  std::map<std::string, int> in_junction_by_arm;
  std::vector<std::string> own_at_start;  ///< the ego route's vehicles at step 0
  int own_on_west_lane0_at_start = 0;     ///< of those, on the west arm's lane 0 (y = -4.8 m)
  std::vector<std::string> rows;          ///< every vehicle of every step, as text
  int max_crossing = 0;
  int crossing_at_start = 0;
  int highest_id_at_start = -1;  ///< n of the last "x<n>" placed by the start
};

Trace run(const std::vector<std::string>& overrides, double duration_s) {
  std::vector<std::string> all = {"run.duration_s=" + std::to_string(duration_s)};
  all.insert(all.end(), overrides.begin(), overrides.end());
  const CosimConfig config = loadCosimConfig(kIni, all);
  CoSimulation sim(config, makeTrafficBackend("libsumo"));
  sim.start();
  Trace t;
  std::map<std::string, std::string> arm_of;
  std::set<std::string> in_junction;
  for (const TrafficVehicle& v : sim.others())
    if (!CrossTraffic::owns(v.id)) {
      if (v.center_m.x() < -10 && std::abs(v.center_m.y() + 4.8) < 0.5)
        ++t.own_on_west_lane0_at_start;
      t.own_at_start.push_back(v.id + " " + std::to_string(v.center_m.x()) + " " +
                               std::to_string(v.center_m.y()));
    }
  do {
    int crossing = 0;
    for (const TrafficVehicle& v : sim.others()) {
      t.rows.push_back(std::to_string(sim.current().step) + " " + v.id + " " +
                       std::to_string(v.center_m.x()) + " " + std::to_string(v.center_m.y()));
      if (!CrossTraffic::owns(v.id)) continue;
      ++crossing;
      if (!arm_of.count(v.id)) {
        // Which arm: the crossroads' arms run west (x < -10), east (x > 10), south (y < -10)
        // and north (y > 10) of the junction at the origin.
        const Eigen::Vector2d c = v.center_m;
        arm_of[v.id] = c.x() < -10   ? "w_in"
                       : c.x() > 10  ? "e_in"
                       : c.y() > 10  ? "n_in"
                       : c.y() < -10 ? "s_in"
                                     : "?";
        t.first_edges_entered.insert(arm_of[v.id]);
      }
      if (v.center_m.norm() < 10.0 && in_junction.insert(v.id).second)
        ++t.in_junction_by_arm[arm_of[v.id]];
    }
    t.max_crossing = std::max(t.max_crossing, crossing);
    if (sim.current().step == 0) {
      t.crossing_at_start = crossing;
      for (const TrafficVehicle& v : sim.others())
        if (CrossTraffic::owns(v.id))
          t.highest_id_at_start = std::max(t.highest_id_at_start, std::stoi(v.id.substr(1)));
    }
  } while (sim.advance());
  EXPECT_EQ(sim.end(), RunEnd::kCompleted) << sim.endMessage();
  return t;
}

TEST(CrossTraffic, VehiclesFromTheOtherArmsCrossTheJunctionReproducibly) {
  const std::vector<std::string> on = {
      "traffic.cross_routes=w_in e_out, e_in w_out, e_in s_out, n_in s_out, n_in e_out, "
      "s_in n_out, s_in w_out"};
  Trace a = run(on, 12.0);
  EXPECT_EQ(a.first_edges_entered, (std::set<std::string>{"w_in", "e_in", "n_in", "s_in"}));
  // 50 veh/km per lane on the west arm's lane 0 and two lanes each of the east and south arms
  // (189.6 m: 9 vehicles a lane) and the north arm (248.9 m: 12): 69 placed at the start, and a
  // few arrivals in the warm-up. SUMO inserts a vehicle only where the one behind it can brake
  // safely (Krauss, 1 s reaction at 50 km/h: a 16 m gap, more than the 15 m that 50 veh/km leave):
  // about every other one gets in at the start, as on the ego's route.
  EXPECT_GE(a.highest_id_at_start, 68);
  EXPECT_LE(a.highest_id_at_start, 76);
  EXPECT_GE(a.crossing_at_start, 34);
  EXPECT_LE(a.crossing_at_start, 76);
  // The lights (crossroads.tll.xml): the west arm alone has green for the first 15 s, so in
  // 12 s its crossing vehicles pass through the junction and the other arms' wait at red.
  EXPECT_GT(a.in_junction_by_arm["w_in"], 2);
  EXPECT_EQ(
      a.in_junction_by_arm["e_in"] + a.in_junction_by_arm["n_in"] + a.in_junction_by_arm["s_in"],
      0);
  const Trace b = run(on, 12.0);
  EXPECT_EQ(a.rows, b.rows);
  // The ego route's own traffic starts as it does without crossing traffic (its own stream).
  const Trace off = run({"traffic.cross_routes="}, 0.05);
  EXPECT_EQ(off.max_crossing, 0);
  EXPECT_EQ(a.own_at_start, off.own_at_start);
  // The route's own traffic fills only the lane that drives the route (the west arm's lane 1):
  // lane 0 turns right or goes straight on, and its vehicles are the crossing traffic's.
  EXPECT_FALSE(off.own_at_start.empty());
  EXPECT_EQ(off.own_on_west_lane0_at_start, 0);
}

}  // namespace
}  // namespace canyon::cosim
