// The paths CSV: header, one row per path, numbers and the interaction list.
#include "channel/sources/PathCsv.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"

namespace canyon::channel {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

TEST(PathCsv, HeaderAndRows) {
  PathSet paths;
  Path los;
  los.gain = std::polar(1e-6, degToRad(30.0));
  los.delay_s = 6.5e-8;
  los.aod_az_rad = degToRad(80.0);
  los.aod_el_rad = degToRad(-10.0);
  los.aoa_az_rad = degToRad(-100.0);
  los.aoa_el_rad = degToRad(10.0);
  paths[0].push_back(los);
  Path two = los;
  two.order = 2;
  two.gain = std::polar(1e-7, degToRad(-90.0));
  two.interactions[0].kind = SurfaceKind::kBuilding;
  two.interactions[0].surface_id = 3;
  two.interactions[0].point_world_m = Eigen::Vector3d(120.0, -24.0, 3.21);
  two.interactions[1].kind = SurfaceKind::kGround;
  two.interactions[1].surface_id = 0;
  two.interactions[1].point_world_m = Eigen::Vector3d(125.0, -10.0, 0.0);
  paths[2].push_back(two);

  std::ostringstream out;
  writePathsCsv(out, paths, nullptr, 45.0);
  const std::vector<std::string> lines = split(out.str(), '\n');
  ASSERT_EQ(lines.size(), 4u);  // header, 2 rows, trailing empty
  EXPECT_EQ(lines[0],
            "array,order,delay_s,power_dbm,phase_deg,aod_az_deg,aod_el_deg,aoa_az_deg,"
            "aoa_el_deg,interactions");
  const std::vector<std::string> r0 = split(lines[1], ',');
  ASSERT_EQ(r0.size(), 10u);
  EXPECT_EQ(r0[0], "0");
  EXPECT_EQ(r0[1], "0");
  EXPECT_NEAR(std::stod(r0[2]), 6.5e-8, 1e-17);
  EXPECT_NEAR(std::stod(r0[3]), 45.0 - 120.0, 1e-4);  // 20 log10(1e-6) = -120 dB
  EXPECT_NEAR(std::stod(r0[4]), 30.0, 1e-4);
  EXPECT_NEAR(std::stod(r0[5]), 80.0, 1e-4);
  EXPECT_NEAR(std::stod(r0[6]), -10.0, 1e-4);
  EXPECT_NEAR(std::stod(r0[7]), -100.0, 1e-4);
  EXPECT_NEAR(std::stod(r0[8]), 10.0, 1e-4);
  EXPECT_EQ(r0[9], "");
  const std::vector<std::string> r1 = split(lines[2], ',');
  ASSERT_EQ(r1.size(), 10u);
  EXPECT_EQ(r1[0], "2");
  EXPECT_EQ(r1[1], "2");
  EXPECT_NEAR(std::stod(r1[3]), 45.0 - 140.0, 1e-4);
  EXPECT_NEAR(std::stod(r1[4]), -90.0, 1e-4);
  EXPECT_EQ(r1[9], "building:3@(120.000;-24.000;3.210)|ground@(125.000;-10.000;0.000)");
}

TEST(PathCsv, SceneLabelsWithoutSeparators) {
  Scene scene;
  Building b;
  b.id = "odd,name|x";
  b.footprint_world_m = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  scene.addBuilding(b);
  PathSet paths;
  Path p;
  p.order = 1;
  p.gain = 1e-5;
  p.interactions[0].kind = SurfaceKind::kBuilding;
  p.interactions[0].surface_id = 1;  // first wall
  paths[1].push_back(p);
  std::ostringstream out;
  writePathsCsv(out, paths, &scene);
  const std::vector<std::string> lines = split(out.str(), '\n');
  ASSERT_GE(lines.size(), 2u);
  const std::vector<std::string> r = split(lines[1], ',');
  ASSERT_EQ(r.size(), 10u);
  EXPECT_EQ(r[9], "building:1[odd_name_x/wall0]@(0.000;0.000;0.000)");
}

}  // namespace
}  // namespace canyon::channel
