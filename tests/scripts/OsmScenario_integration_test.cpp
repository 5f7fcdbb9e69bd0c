// scripts/osm_scenario.sh on a hand-made OpenStreetMap file (tests/scripts/data/osm_town.osm):
// netconvert and polyconvert run, the loader reads the buildings' tags as polyconvert keeps
// them, the chosen route stays in the BS's sector, bad input stops with a message naming it and
// leaves nothing, and `cosim run` runs the whole loop on the scenario it wrote.
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "channel/raytrace/SceneLoader.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/config/EgoRoute.h"
#include "cosim/records/OrderedJsonFile.h"
#include "cosim/sumo/CrossTraffic.h"
#include "driver_model/LanePolyline.h"
#include "tests/cosim/ScratchDirTest.h"
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {

namespace fs = std::filesystem;

const std::string kScript = CANYON_SOURCE_DIR "/scripts/osm_scenario.sh";
const std::string kMap = CANYON_SOURCE_DIR "/tests/scripts/data/osm_town.osm";
// On the south-east corner of Main Street and Cross Street (the net's frame: the map's local
// metres + 150 m in y), 10 m up, looking north-west over the junction.
const std::string kBs = "170,130,10,135";

class OsmScenario : public testing::ScratchDirTest {
 protected:
  // Runs the script with `args`; its exit status, its output in *log.
  int script(const std::string& args, std::string* log) {
    const fs::path log_file = dir_ / "script.log";
    const std::string cmd = kScript + " " + args + " > " + log_file.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    *log = testing::slurp(log_file);
    fs::remove(log_file);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // The directory holds nothing but `keep` (no scenario, no staging folder).
  void expectOnly(const std::vector<std::string>& keep) {
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, keep);
  }
};

double degrees(double rad) {
  return rad * 180.0 / std::numbers::pi;
}

// The OSM way (piece) an edge of the net was made from: netconvert --numerical-ids renumbers the
// edges and keeps the original id as the lanes' param origId.
std::string origIdOf(const std::string& net_text, const std::string& edge) {
  const std::size_t at = net_text.find("<edge id=\"" + edge + "\"");
  if (at == std::string::npos) return "(no edge " + edge + ")";
  const std::string key = "<param key=\"origId\" value=\"";
  const std::size_t p = net_text.find(key, at);
  if (p == std::string::npos || p > net_text.find("</edge>", at)) return "(no origId)";
  const std::size_t b = p + key.size();
  return net_text.substr(b, net_text.find('"', b) - b);
}

// The edge made from OSM way (piece) `orig`.
std::string edgeWithOrigId(const std::string& net_text, const std::string& orig) {
  const std::size_t p = net_text.find("<param key=\"origId\" value=\"" + orig + "\"/>");
  if (p == std::string::npos) return "(none)";
  const std::size_t at = net_text.rfind("<edge id=\"", p);
  if (at == std::string::npos) return "(none)";
  const std::size_t b = at + 10;
  return net_text.substr(b, net_text.find('"', b) - b);
}

// The junction an edge of the net ends at (its `to`).
std::string junctionAfter(const std::string& net_text, const std::string& edge) {
  const std::size_t at = net_text.find("<edge id=\"" + edge + "\"");
  if (at == std::string::npos) return "(no edge " + edge + ")";
  const std::size_t p = net_text.find(" to=\"", at);
  if (p == std::string::npos || p > net_text.find('>', at)) return "(no to)";
  return net_text.substr(p + 5, net_text.find('"', p + 5) - p - 5);
}

// The drive (ego.start_s_m + speed x duration) stays on the route and in the BS's sector:
// azimuth within sector_az_max_deg of the boresight, elevation in [el_min, el_max] at the roof
// arrays, within the script's 100 m; returns its length, m.
double expectDriveInSector(const CosimConfig& c) {
  checkEgoOnRoad(c);
  const RouteLane lane = egoRouteLane(c);
  const driver::LanePolyline line(lane.shape_m);
  const double s0 = *c.ego.start_s_m;
  const double s1 = s0 + c.ego.speed_kmh / 3.6 * c.run.duration_s;
  EXPECT_LT(s1, line.length() - 5.0) << "the drive must end before the route does";
  const Eigen::Vector3d bs = c.bs.position_world_m;
  for (double s = s0; s <= s1; s += 1.0) {
    const Eigen::Vector2d d = line.pointAt(s) - bs.head<2>();
    const double off =
        std::remainder(degrees(std::atan2(d.y(), d.x()) - c.bs.boresight_az_world_rad), 360.0);
    EXPECT_LE(std::abs(off), c.bs_sector.az_max_deg) << "s = " << s;
    const double el = degrees(std::atan2(c.ego_arrays.height_m - bs.z(), d.norm()));
    EXPECT_GE(el, c.bs_sector.el_min_deg) << "s = " << s;
    EXPECT_LE(el, c.bs_sector.el_max_deg) << "s = " << s;
    EXPECT_LE(d.norm(), 100.0) << "s = " << s;
  }
  return s1 - s0;
}

TEST_F(OsmScenario, WritesAScenarioWhoseRouteStaysInTheSector) {
  std::string log;
  const fs::path out = dir_ / "town";
  ASSERT_EQ(script(kMap + " " + out.string() + " --bs " + kBs, &log), 0) << log;
  for (const char* f : {"default.ini", "map.net.xml", "map.poly.xml", "map.sumocfg"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  expectOnly({"town"});

  // The buildings, as polyconvert --all-attributes keeps their tags: heights with units and
  // from storeys (3 m), materials, the one without a height at the ini's stated default (10 m,
  // concrete), the grass area and the courtyard dropped.
  const CosimConfig c = loadCosimConfig((out / "default.ini").string(), {});
  EXPECT_DOUBLE_EQ(c.scenario.building_tags.default_height_m, 10.0);
  channel::BuildingsReport report;
  const std::vector<channel::Building> b =
      channel::loadBuildings(c.scenario.buildings_file, c.scenario.building_tags, &report);
  std::map<std::string, std::pair<double, channel::MaterialId>> by_id;
  for (const channel::Building& x : b) by_id[x.id] = {x.height_m, x.material};
  using M = channel::MaterialId;
  EXPECT_EQ(by_id, (std::map<std::string, std::pair<double, M>>{{"100", {12.0, M::kGlass}},
                                                                {"101", {18.0, M::kConcrete}},
                                                                {"102", {20.0, M::kConcrete}},
                                                                {"103", {30.0, M::kGlass}},
                                                                {"105", {10.0, M::kConcrete}},
                                                                {"110", {15.0, M::kGlass}}}));
  EXPECT_EQ(report.skipped,
            (std::vector<std::string>{"104 (type landuse)", "111 (courtyard of 110)"}));
  ASSERT_EQ(report.warnings.size(), 2u);  // the default height, the courtyard
  EXPECT_NE(report.warnings[0].find("polygon '105'"), std::string::npos) << report.warnings[0];

  // The longest drive in the sector (within 100 m of the BS): east on Main Street and left at
  // the junction into Cross Street (Main Street east of the BS leaves the sector at once, Link
  // Street is 170 m away).
  EXPECT_NEAR(degrees(c.bs.boresight_az_world_rad), 135.0, 1e-9);
  const std::string net = testing::slurp(out / "map.net.xml");
  std::vector<std::string> ways;
  for (const std::string& e : c.scenario.route) ways.push_back(origIdOf(net, e));
  EXPECT_EQ(ways, (std::vector<std::string>{"1000#0", "1001#1"}));
  // OSM's traffic signals at that junction became a traffic light; the footway is no car road.
  EXPECT_NE(net.find("<tlLogic id="), std::string::npos);
  EXPECT_EQ(edgeWithOrigId(net, "1004"), "(none)");
  const double drive_m = expectDriveInSector(c);
  EXPECT_GT(drive_m, 120.0);
  // Traffic from the other roads into the route's junction: routes from every road that ends
  // there but the route's own, onto the roads their lanes lead to; the net drives each one.
  const std::string junction = junctionAfter(net, c.scenario.route.front());
  std::vector<std::string> from_ways;
  const auto cross = parseCrossRoutes(c.traffic.cross_routes);
  for (const std::vector<std::string>& r : cross) {
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(junctionAfter(net, r[0]), junction) << r[0];
    EXPECT_EQ(std::count(c.scenario.route.begin(), c.scenario.route.end(), r[0]), 0) << r[0];
    if (std::find(from_ways.begin(), from_ways.end(), origIdOf(net, r[0])) == from_ways.end())
      from_ways.push_back(origIdOf(net, r[0]));
  }
  EXPECT_GE(from_ways.size(), 2u) << c.traffic.cross_routes;
  EXPECT_EQ(crossRouteLanes(c.scenario.net_file, cross, c.scenario.route).size(), cross.size());
}

TEST_F(OsmScenario, TheGivenRouteIntoAnEmptyDirectory) {
  std::string log;
  const fs::path out = dir_ / "north";
  fs::create_directory(out);  // an empty directory is taken
  // The same net as the script makes (netconvert is deterministic): Cross Street's edges.
  ASSERT_EQ(script(kMap + " " + (dir_ / "first").string() + " --bs " + kBs, &log), 0) << log;
  const std::string net = testing::slurp(dir_ / "first" / "map.net.xml");
  const std::vector<std::string> route = {edgeWithOrigId(net, "1001#0"),
                                          edgeWithOrigId(net, "1001#1")};
  fs::remove_all(dir_ / "first");
  ASSERT_EQ(
      script(kMap + " " + out.string() + " --bs " + kBs + " --route " + route[0] + "," + route[1],
             &log),
      0)
      << log;
  const CosimConfig c = loadCosimConfig((out / "default.ini").string(), {});
  EXPECT_EQ(c.scenario.route, route);
  // Cross Street from the south: most of its southern arm is behind the BS (the sector begins
  // 18 m before the junction), the drive goes on along the northern arm.
  EXPECT_GT(*c.ego.start_s_m, 100.0);
  EXPECT_GT(expectDriveInSector(c), 100.0);
}

TEST_F(OsmScenario, TheBsInDegreesIsProjectedAsTheMapIs) {
  // kBs's point in WGS84: local (170, -20) m from the map's origin at 48 N 9 E.
  std::string log;
  const fs::path out = dir_ / "deg";
  ASSERT_EQ(script(kMap + " " + out.string() + " --bs-lonlat 9.0022780,47.9998201,10,135", &log), 0)
      << log;
  const CosimConfig c = loadCosimConfig((out / "default.ini").string(), {});
  EXPECT_NEAR(c.bs.position_world_m.x(), 170.0, 0.5);
  EXPECT_NEAR(c.bs.position_world_m.y(), 130.0, 0.5);
  EXPECT_DOUBLE_EQ(c.bs.position_world_m.z(), 10.0);
  EXPECT_GT(expectDriveInSector(c), 120.0);
  expectOnly({"deg"});
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(out))
    files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"default.ini", "map.net.xml", "map.poly.xml",
                                             "map.sumocfg", "netconvert.log", "polyconvert.log"}));
}

TEST_F(OsmScenario, BadInputStopsNamingItAndLeavesNothing) {
  const std::string out = (dir_ / "bad").string();
  const std::string ok = kMap + " " + out;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"no-such.osm " + out + " --bs " + kBs, "no-such.osm: no such file"},
      {ok, "--bs X,Y,Z,AZ_DEG is required"},
      {ok + " --bs 170,130,10", "--bs '170,130,10': expected X,Y,Z,AZ_DEG"},
      {ok + " --bs 170,130,ten,135", "expected X,Y,Z,AZ_DEG"},
      {ok + " --bs-lonlat 9.0022780,147.9998201,10,135", "LAT in [-85, 85] degrees"},
      {ok + " --bs 170,130,10,135 --bs-lonlat 9.002278,47.99982,10,135", "give one of them"},
      {ok + " --bs-lonlat 9.0022780,47.9998201,0,135", "Z = 0 m: allowed [0.1, 500] m"},
      {ok + " --bs 170,130,0,135", "Z = 0 m: allowed [0.1, 500] m"},
      {ok + " --bs 170,130,10,200", "AZ_DEG = 200: allowed [-180, 180]"},
      {ok + " --bs " + kBs + " --route 1003,nowhere", "no edge 'nowhere'"},
      {ok + " --bs " + kBs + " --route 1003,1002", "no connection from lane 0 of edge '1003'"},
      {ok + " --bs 2000,2000,10,45", "no route in the BS's sector"},
      {ok + " --bs " + kBs + " --speed-kmh 500", "--speed-kmh '500': allowed [1, 200] km/h"},
      {ok + " --bs " + kBs + " --max-range-m 5", "--max-range-m '5': allowed [10, 1000] m"},
      {ok + " --bs " + kBs + " --frobnicate", "unknown option '--frobnicate'"},
      {ok + " --bs 190,100,10,135", "the BS stands inside building '102'"},
  };
  for (const auto& [args, message] : cases) {
    std::string log;
    EXPECT_EQ(script(args, &log), 2) << args << "\n" << log;
    EXPECT_NE(log.find(message), std::string::npos) << args << "\n" << log;
    expectOnly({});
  }
  // A folder with something in it is never written into.
  fs::create_directory(out);
  std::ofstream(fs::path(out) / "mine.txt") << "keep";
  std::string log;
  EXPECT_EQ(script(ok + " --bs " + kBs, &log), 2) << log;
  EXPECT_NE(log.find("exists and is not empty"), std::string::npos) << log;
  expectOnly({"bad"});
  std::vector<std::string> inside;
  for (const fs::directory_entry& e : fs::directory_iterator(out))
    inside.push_back(e.path().filename().string());
  EXPECT_EQ(inside, std::vector<std::string>{"mine.txt"});
}

TEST_F(OsmScenario, CosimRunsTheWholeLoopOnIt) {
  std::string log;
  const fs::path out = dir_ / "town";
  ASSERT_EQ(script(kMap + " " + out.string() + " --bs " + kBs, &log), 0) << log;
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " run --config " +
                          (out / "default.ini").string() +
                          " --set run.duration_s=1 --set metrics.mcrb_every_steps=0 --out " +
                          (dir_ / "run").string() + " > " + (dir_ / "log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::slurp(dir_ / "log");
  const nlohmann::ordered_json s = readJsonFile(dir_ / "run" / "summary.json");
  EXPECT_EQ(memberText(s, "end"), "completed");
  EXPECT_EQ(s.value("steps", 0), 100);
  EXPECT_GE(s.value("/availability/wls"_json_pointer, -1.0), 0.8);
  EXPECT_GT(s.value("/position_error_m/fused/p50"_json_pointer, -1.0), 0.0);
}

}  // namespace
}  // namespace canyon::cosim
