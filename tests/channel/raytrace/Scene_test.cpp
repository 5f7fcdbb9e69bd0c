// Scene geometry: faces and normals from footprints of either winding, non-convex footprints,
// vehicle boxes, and segment blockage.
#include "channel/raytrace/Scene.h"

#include <string>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"
#include "channel/raytrace/SceneLoader.h"

namespace canyon::channel {
namespace {

const std::string kData = std::string(CANYON_SOURCE_DIR) + "/tests/channel/data/";

Building box(const std::string& id, double x0, double y0, double x1, double y1, double h) {
  Building b;
  b.id = id;
  b.footprint_world_m = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  b.height_m = h;
  return b;
}

// Every wall normal points away from the footprint's centroid, whatever the file's winding.
TEST(Scene, WallNormalsPointOutwardForBothWindings) {
  const Scene scene = loadScene(kData + "windings.poly.xml");
  for (const Face& f : scene.faces()) {
    if (f.kind != SurfaceKind::kBuilding || f.roof_of_building >= 0) continue;
    const Building& b = scene.buildings()[static_cast<std::size_t>(f.owner)];
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : b.footprint_world_m) centroid += p;
    centroid /= static_cast<double>(b.footprint_world_m.size());
    const Eigen::Vector3d mid = f.origin_world_m + 0.5 * f.length_u_m * f.axis_u_world;
    const Eigen::Vector2d out = mid.head<2>() - centroid;
    if (b.id != "ell") {  // the vertex centroid test holds for convex footprints only
      EXPECT_GT(out.dot(f.normal_world.head<2>()), 0.0) << b.id << " wall " << f.local_index;
    }
    EXPECT_NEAR(f.normal_world.z(), 0.0, 1e-15);
    EXPECT_NEAR(f.normal_world.norm(), 1.0, 1e-12);
    EXPECT_NEAR(f.length_v_m, b.height_m, 1e-12);
    // A point just in front of the wall's middle is outside the building (not blocked from
    // a point further out).
    const Eigen::Vector3d p = mid + Eigen::Vector3d(0, 0, 1) + 0.01 * f.normal_world;
    EXPECT_FALSE(scene.segmentBlocked(p, p + 5.0 * f.normal_world, -1, -1));
    // ... and a point just behind it is inside.
    const Eigen::Vector3d q = mid + Eigen::Vector3d(0, 0, 1) - 0.01 * f.normal_world;
    EXPECT_TRUE(scene.segmentBlocked(q, q + 5.0 * f.normal_world, -1, -1));
  }
}

TEST(Scene, NonConvexFootprintBlocksOnlyInside) {
  const Scene scene = loadScene(kData + "windings.poly.xml");
  // The L: x 60..80, y 0..5 plus x 60..65, y 5..20. Its notch (x 65..80, y 5..20) is free.
  const Eigen::Vector3d in_notch_a(70, 10, 2), in_notch_b(79, 19, 2);
  EXPECT_FALSE(scene.segmentBlocked(in_notch_a, in_notch_b, -1, -1));
  EXPECT_TRUE(scene.segmentBlocked(Eigen::Vector3d(70, -3, 2), in_notch_a, -1, -1));  // foot
  EXPECT_TRUE(scene.segmentBlocked(Eigen::Vector3d(55, 10, 2), in_notch_a, -1, -1));  // stem
  EXPECT_FALSE(scene.segmentBlocked(Eigen::Vector3d(55, 10, 12), Eigen::Vector3d(70, 10, 12), -1,
                                    -1));  // over the roof (10.5 m)
  // Roof containment follows the polygon, not its bounding box.
  int roof = -1;
  for (int f = 0; f < static_cast<int>(scene.faces().size()); ++f)
    if (scene.faces()[static_cast<std::size_t>(f)].roof_of_building == 2) roof = f;
  ASSERT_GE(roof, 0);
  EXPECT_TRUE(scene.faceContains(roof, Eigen::Vector3d(62, 15, 10.5), 1e-9));
  EXPECT_FALSE(scene.faceContains(roof, Eigen::Vector3d(75, 15, 10.5), 1e-9));
}

TEST(Scene, VehicleBoxFacesAndBlockage) {
  Scene scene;
  scene.addBuilding(box("b", 0, 10, 50, 20, 20));
  VehicleBox truck;
  truck.id = "truck_1";
  truck.center_world_m = Eigen::Vector2d(20, 0);
  truck.heading_rad = 0.5;
  truck.length_m = 13;
  truck.width_m = 2.6;
  truck.height_m = 3;
  scene.setVehicles({truck});
  ASSERT_EQ(scene.numVehicles(), 1);
  ASSERT_EQ(static_cast<int>(scene.faces().size()), scene.numStaticFaces() + kFacesPerVehicle);
  const Face& front = scene.faces()[static_cast<std::size_t>(scene.numStaticFaces())];
  EXPECT_EQ(front.kind, SurfaceKind::kVehicle);
  EXPECT_NEAR(front.normal_world.x(), std::cos(0.5), 1e-12);
  EXPECT_NEAR(front.normal_world.y(), std::sin(0.5), 1e-12);
  EXPECT_NEAR(front.plane_offset_m, front.normal_world.head<2>().dot(truck.center_world_m) + 6.5,
              1e-12);
  EXPECT_EQ(scene.faceLabel(scene.numStaticFaces()), "truck_1/front");
  EXPECT_EQ(scene.faceLabel(scene.numStaticFaces() + kVehicleRoof), "truck_1/roof");
  // Through the truck at 1.5 m: blocked; above it: free.
  EXPECT_TRUE(
      scene.segmentBlocked(Eigen::Vector3d(20, -10, 1.5), Eigen::Vector3d(20, 0, 1.5), -1, -1));
  EXPECT_FALSE(
      scene.segmentBlocked(Eigen::Vector3d(20, -10, 3.5), Eigen::Vector3d(20, 9, 3.5), -1, -1));
  // A segment ending on the truck's face is not blocked by the truck itself.
  const Eigen::Vector3d on_left =
      scene.faces()[static_cast<std::size_t>(scene.numStaticFaces() + kVehicleLeft)]
          .origin_world_m +
      Eigen::Vector3d(0, 0, 1.0) + (-6.5) * Eigen::Vector3d(std::cos(0.5), std::sin(0.5), 0);
  EXPECT_FALSE(scene.segmentBlocked(on_left, on_left + Eigen::Vector3d(-3, 8, 0),
                                    scene.numStaticFaces() + kVehicleLeft, -1));
  // Replacing the vehicles keeps the static part.
  scene.setVehicles({});
  EXPECT_EQ(static_cast<int>(scene.faces().size()), scene.numStaticFaces());
  EXPECT_FALSE(
      scene.segmentBlocked(Eigen::Vector3d(20, -10, 1.5), Eigen::Vector3d(20, 9, 1.5), -1, -1));
}

// The ego's body: a 5 x 2 x 1.6 m box at the origin heading +y, as a blocker only. Analytic
// cases: a ray through the roof box is blocked, one above the roof plane is not; setVehicles
// removes the body again; it adds no reflecting face.
TEST(Scene, EgoBodyBlocksThroughTheBoxOnly) {
  Scene scene;
  VehicleBox body;
  body.center_world_m = Eigen::Vector2d(0.0, 0.0);
  body.heading_rad = kPi / 2.0;  // length along y: the box is x in [-1, 1], y in [-2.5, 2.5]
  body.length_m = 5.0;
  body.width_m = 2.0;
  body.height_m = 1.6;
  scene.setVehicles({});
  const std::size_t faces = scene.faces().size();
  scene.addEgoBody(body);
  EXPECT_TRUE(scene.hasEgoBody());
  EXPECT_EQ(scene.faces().size(), faces);  // no reflectors
  // Across the car at 1.5 m, under the roof: blocked (by the vehicles' blockers too).
  const Eigen::Vector3d left(-5.0, 0.0, 1.5), right(5.0, 0.0, 1.5);
  EXPECT_TRUE(scene.segmentBlocked(left, right, -1, -1));
  EXPECT_TRUE(scene.segmentBlockedByVehicles(left, right, -1, -1));
  // From the left array (x = -1 on the body's left side, at the roof's height 1.6 m) to a BS to
  // the right at 5 m: rises from 1.6 m, so it never enters the box.
  const Eigen::Vector3d array(-1.0, 0.0, 1.6), bs(20.0, 0.0, 5.0);
  EXPECT_FALSE(scene.segmentBlocked(array, bs, -1, -1));
  // The same array to a BS at 1.0 m on the right: the ray descends through the body.
  EXPECT_TRUE(scene.segmentBlocked(array, Eigen::Vector3d(20.0, 0.0, 1.0), -1, -1));
  // A ray above the roof plane (z = 1.7 m everywhere) crosses the footprint unblocked.
  EXPECT_FALSE(
      scene.segmentBlocked(Eigen::Vector3d(-5, 0, 1.7), Eigen::Vector3d(5, 0, 1.7), -1, -1));
  // Leaving the right side outward at the array's height: not blocked.
  EXPECT_FALSE(
      scene.segmentBlocked(Eigen::Vector3d(1.0, 0.0, 1.6), Eigen::Vector3d(9, -3, 0.5), -1, -1));
  // The next step's setVehicles removes the body.
  scene.setVehicles({});
  EXPECT_FALSE(scene.hasEgoBody());
  EXPECT_FALSE(scene.segmentBlocked(left, right, -1, -1));
}

TEST(Scene, CheckFootprint) {
  std::vector<Eigen::Vector2d> cleaned;
  std::string why;
  EXPECT_TRUE(Scene::checkFootprint({{0, 0}, {1, 0}, {1, 1}, {0, 0}}, &cleaned, &why));
  EXPECT_EQ(cleaned.size(), 3u);
  EXPECT_FALSE(Scene::checkFootprint({{0, 0}, {1, 0}, {2, 0}}, &cleaned, &why));  // no area
  EXPECT_FALSE(Scene::checkFootprint({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, &cleaned, &why));
}

}  // namespace
}  // namespace canyon::channel
