// Diffuse scattering in the tracer: one tile's scattered power integrated over the half-space
// against S^2 times the power it intercepts (closed form), the specular reflection reduced by
// exactly sqrt(1 - S^2), the two-hop geometry, the interaction kinds, determinism across thread
// counts, and the default (off) leaving every path unchanged.
#include "channel/raytrace/DiffuseScattering.h"

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"
#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/SceneLoader.h"
#include "channel/sources/SyntheticTraffic.h"

namespace canyon::channel {
namespace {

constexpr double kLambda = kSpeedOfLight_mps / 73e9;

Building box(const std::string& id, double x0, double y0, double x1, double y1, double h) {
  Building b;
  b.id = id;
  b.footprint_world_m = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  b.height_m = h;
  return b;
}

radio::BsArray bsAt(const Eigen::Vector3d& p) {
  radio::BsArray bs;
  bs.position_world_m = p;
  return bs;
}

radio::EgoArrayLayout pointLayout(double height) {
  radio::EgoArrayLayout layout;
  for (radio::RoofArray& a : layout.arrays) a.offset_vehicle_m.setZero();
  layout.height_m = height;
  return layout;
}

TrafficSnapshot egoAt(double x, double y) {
  TrafficSnapshot s;
  s.ego.center_world_m = Eigen::Vector2d(x, y);
  return s;
}

int faceOf(const Scene& scene, int building, int local_index) {
  for (int f = 0; f < static_cast<int>(scene.faces().size()); ++f) {
    const Face& face = scene.faces()[static_cast<std::size_t>(f)];
    if (face.kind == SurfaceKind::kBuilding && face.owner == building &&
        face.local_index == local_index)
      return f;
  }
  return -1;
}

FresnelCoefficients perfectConductor(const Face&, double) {
  return {};
}

TEST(DiffuseScattering, OneTileScattersSSquaredOfTheInterceptedPower) {
  // A 1 m cube: its south wall (normal -y) is one tile of 1 m^2 centred at (0.5, 0, 0.5).
  Scene scene;
  scene.addBuilding(box("cube", 0, 0, 1, 1, 1));
  const int wall = faceOf(scene, 0, 0);
  ASSERT_GE(wall, 0);
  const Eigen::Vector3d c(0.5, 0.0, 0.5);
  const Eigen::Vector3d n(0, -1, 0), t1(1, 0, 0), t2(0, 0, 1);
  for (double theta_deg : {0.0, 30.0, 70.0}) {
    const double ti = degToRad(theta_deg), r_i = 20.0;
    const Eigen::Vector3d tx = c + r_i * (std::sin(ti) * t1 + std::cos(ti) * n);
    DiffuseSettings s;
    s.wavelength_m = kLambda;
    s.tile_size_m = 1.0;
    s.two_hop = false;
    s.tile_ground = false;
    s.bs_pattern = ElementPattern::kIsotropic;
    s.ego_pattern = ElementPattern::kIsotropic;
    DiffuseScatterer scatterer(scene, bsAt(tx), s, perfectConductor);
    scatterer.beginStep(scene);
    // Received power of an isotropic antenna -> power density: times 4 pi / lambda^2.
    const int n_theta = 90, n_phi = 180;
    const double r_s = 10.0, dt = 0.5 * kPi / n_theta, dp = 2.0 * kPi / n_phi;
    double scattered = 0.0;
    std::vector<Path> paths;
    for (int i = 0; i < n_theta; ++i) {
      const double t = (i + 0.5) * dt;
      for (int j = 0; j < n_phi; ++j) {
        const double p = (j + 0.5) * dp;
        const Eigen::Vector3d u =
            std::sin(t) * std::cos(p) * t1 + std::sin(t) * std::sin(p) * t2 + std::cos(t) * n;
        paths.clear();
        scatterer.addPaths(scene, 0, c + r_s * u, 0.0, &paths);
        for (const Path& path : paths) {
          if (path.interactions[0].surface_id != wall) continue;
          EXPECT_EQ(path.order, 1);
          EXPECT_EQ(path.interactions[0].mechanism, InteractionKind::kDiffuse);
          EXPECT_NEAR(path.delay_s * kSpeedOfLight_mps, r_i + r_s, 1e-9);
          scattered += std::norm(path.gain) * 4.0 * kPi / (kLambda * kLambda) * r_s * r_s *
                       std::sin(t) * dt * dp;
        }
      }
    }
    const double s_wall = defaultScattering(MaterialId::kConcrete).s;
    const double intercepted = 1.0 * std::cos(ti) / (4.0 * kPi * r_i * r_i);
    EXPECT_NEAR(scattered, s_wall * s_wall * intercepted, 1e-3 * scattered)
        << "theta_i " << theta_deg;
  }
}

ImageMethodTracerOptions isotropic(int order) {
  ImageMethodTracerOptions o;
  o.max_order = order;
  o.bs_pattern = ElementPattern::kIsotropic;
  o.ego_pattern = ElementPattern::kIsotropic;
  return o;
}

const Path* firstOf(const std::vector<Path>& paths, int order, InteractionKind last) {
  for (const Path& p : paths)
    if (p.order == order &&
        (order == 0 || p.interactions[static_cast<std::size_t>(order - 1)].mechanism == last))
      return &p;
  return nullptr;
}

TEST(DiffuseScattering, SpecularReflectionReducedBySqrtOneMinusSSquared) {
  Scene scene;
  scene.addBuilding(box("wall", -50, 10, 50, 20, 30));
  ImageMethodTracerOptions off = isotropic(1);
  off.reflect_off_ground = false;
  ImageMethodTracerOptions on = off;
  on.diffuse = true;
  const Eigen::Vector3d tx(-10, 0, 5), rx(20, 2, 3);
  PathSet a, b;
  ImageMethodTracer(scene, bsAt(tx), pointLayout(rx.z()), off).paths(egoAt(rx.x(), rx.y()), &a);
  ImageMethodTracer(scene, bsAt(tx), pointLayout(rx.z()), on).paths(egoAt(rx.x(), rx.y()), &b);
  const Path* los_a = firstOf(a[0], 0, InteractionKind::kReflection);
  const Path* los_b = firstOf(b[0], 0, InteractionKind::kReflection);
  const Path* spec_a = firstOf(a[0], 1, InteractionKind::kReflection);
  const Path* spec_b = firstOf(b[0], 1, InteractionKind::kReflection);
  ASSERT_TRUE(los_a && los_b && spec_a && spec_b);
  EXPECT_EQ(los_a->gain, los_b->gain);
  const double s = defaultScattering(MaterialId::kConcrete).s;
  EXPECT_NEAR(std::abs(spec_b->gain / spec_a->gain - std::sqrt(1.0 - s * s)), 0.0, 1e-12);
  // And the wall adds diffuse paths, each weaker than the specular one here.
  const Path* diffuse = firstOf(b[0], 1, InteractionKind::kDiffuse);
  ASSERT_TRUE(diffuse);
  EXPECT_LT(std::norm(diffuse->gain), std::norm(spec_b->gain));
}

TEST(DiffuseScattering, TwoHopPathBouncesSpecularlyOnTheGroundFirst) {
  Scene scene;
  scene.addBuilding(box("wall", -50, 10, 50, 20, 30));
  ImageMethodTracerOptions o = isotropic(1);
  o.diffuse = true;
  o.diffuse_max_paths = 4096;
  const Eigen::Vector3d tx(-10, 0, 5), rx(20, 2, 3);
  PathSet out;
  ImageMethodTracer(scene, bsAt(tx), pointLayout(rx.z()), o).paths(egoAt(rx.x(), rx.y()), &out);
  int two_hop = 0;
  for (const Path& p : out[0]) {
    if (p.order != 2) continue;
    const Interaction& bounce = p.interactions[0];
    const Interaction& tile = p.interactions[1];
    ASSERT_EQ(bounce.mechanism, InteractionKind::kReflection);
    ASSERT_EQ(tile.mechanism, InteractionKind::kDiffuse);
    if (bounce.kind != SurfaceKind::kGround) continue;
    ++two_hop;
    EXPECT_EQ(tile.kind, SurfaceKind::kBuilding);
    EXPECT_NEAR(bounce.point_world_m.z(), 0.0, 1e-12);
    // Specular at the ground: the bounce lies on the line from the BS's image to the tile.
    const Eigen::Vector3d image(tx.x(), tx.y(), -tx.z());
    const Eigen::Vector3d to_tile = (tile.point_world_m - image).normalized();
    const Eigen::Vector3d to_bounce = (bounce.point_world_m - image).normalized();
    EXPECT_NEAR((to_tile - to_bounce).norm(), 0.0, 1e-9);
    const double length = (bounce.point_world_m - tx).norm() +
                          (tile.point_world_m - bounce.point_world_m).norm() +
                          (rx - tile.point_world_m).norm();
    EXPECT_NEAR(p.delay_s * kSpeedOfLight_mps, length, 1e-9);
  }
  EXPECT_GT(two_hop, 0);
}

const Scene& canyon() {
  static const Scene scene =
      loadScene(std::string(CANYON_SOURCE_DIR) + "/scenarios/urban_canyon/canyon.poly.xml");
  return scene;
}

TrafficSnapshot canyonSnapshot(double ego_x) {
  SyntheticTrafficOptions traffic;
  traffic.num_vehicles = 50;
  EgoPose ego;
  ego.center_world_m = Eigen::Vector2d(ego_x, -1.75);
  return makeSyntheticTraffic(traffic, ego);
}

TEST(DiffuseScattering, KindsAreTaggedAndEveryInteractionLiesOnItsFace) {
  ImageMethodTracerOptions o;
  o.diffuse = true;
  o.diffraction = true;
  ImageMethodTracer tracer(canyon(), radio::BsArray{}, radio::EgoArrayLayout{}, o);
  PathSet out;
  tracer.paths(canyonSnapshot(130.0), &out);
  int counts[3] = {0, 0, 0};
  for (const std::vector<Path>& paths : out) {
    for (const Path& p : paths) {
      int diffuse = 0, diffraction = 0;
      for (int i = 0; i < p.order; ++i) {
        const Interaction& in = p.interactions[static_cast<std::size_t>(i)];
        diffuse += in.mechanism == InteractionKind::kDiffuse ? 1 : 0;
        diffraction += in.mechanism == InteractionKind::kDiffraction ? 1 : 0;
        const Face& f = tracer.scene().faces()[static_cast<std::size_t>(in.surface_id)];
        EXPECT_EQ(in.kind, f.kind);
        EXPECT_NEAR(f.normal_world.dot(in.point_world_m) - f.plane_offset_m, 0.0, 1e-6);
      }
      if (diffuse > 0) {
        EXPECT_EQ(diffuse, 1);
        EXPECT_EQ(p.interactions[static_cast<std::size_t>(p.order - 1)].mechanism,
                  InteractionKind::kDiffuse);  // the last interaction
        EXPECT_LE(p.order, 2);
        ++counts[2];
      } else if (diffraction > 0) {
        EXPECT_EQ(p.order, 1);
        ++counts[1];
      } else {
        ++counts[0];
      }
    }
  }
  EXPECT_GT(counts[0], 0);
  EXPECT_GT(counts[1], 0);
  EXPECT_GT(counts[2], 0);
}

std::vector<const Path*> diffusePaths(const std::vector<Path>& paths) {
  std::vector<const Path*> out;
  for (const Path& p : paths)
    if (p.interactions[static_cast<std::size_t>(std::max(p.order - 1, 0))].mechanism ==
            InteractionKind::kDiffuse &&
        p.order > 0)
      out.push_back(&p);
  return out;
}

TEST(DiffuseScattering, PrunedSelectionEqualsTheStrongestOfAllTiles) {
  // The best-first search over bounded patches must keep exactly the max_paths strongest
  // unblocked tiles: compare with the strongest of (nearly) every tile above the floor.
  ImageMethodTracerOptions few;
  few.diffuse = true;
  few.diffuse_max_paths = 16;
  ImageMethodTracerOptions all = few;
  all.diffuse_max_paths = 4096;
  ImageMethodTracer a(canyon(), radio::BsArray{}, radio::EgoArrayLayout{}, few);
  ImageMethodTracer b(canyon(), radio::BsArray{}, radio::EgoArrayLayout{}, all);
  PathSet pa, pb;
  a.paths(canyonSnapshot(140.0), &pa);
  b.paths(canyonSnapshot(140.0), &pb);
  for (int k = 0; k < radio::kNumEgoArrays; ++k) {
    const std::vector<const Path*> x = diffusePaths(pa[static_cast<std::size_t>(k)]);
    const std::vector<const Path*> y = diffusePaths(pb[static_cast<std::size_t>(k)]);
    ASSERT_EQ(x.size(), 16u);
    ASSERT_GT(y.size(), x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i]->gain, y[i]->gain) << "array " << k << " rank " << i;
      EXPECT_EQ(x[i]->delay_s, y[i]->delay_s);
    }
  }
}

TEST(DiffuseScattering, SameResultsWithOneAndTwoThreads) {
  ImageMethodTracerOptions o;
  o.diffuse = true;
  o.diffraction = true;
  o.num_threads = 1;
  ImageMethodTracerOptions o2 = o;
  o2.num_threads = 2;
  ImageMethodTracer t1(canyon(), radio::BsArray{}, radio::EgoArrayLayout{}, o);
  ImageMethodTracer t2(canyon(), radio::BsArray{}, radio::EgoArrayLayout{}, o2);
  for (double x : {110.0, 130.0, 150.0}) {
    PathSet a, b;
    t1.paths(canyonSnapshot(x), &a);
    t2.paths(canyonSnapshot(x), &b);
    for (int k = 0; k < radio::kNumEgoArrays; ++k) {
      const auto& pa = a[static_cast<std::size_t>(k)];
      const auto& pb = b[static_cast<std::size_t>(k)];
      ASSERT_EQ(pa.size(), pb.size());
      for (std::size_t i = 0; i < pa.size(); ++i) {
        EXPECT_EQ(pa[i].gain, pb[i].gain);
        EXPECT_EQ(pa[i].delay_s, pb[i].delay_s);
        EXPECT_EQ(pa[i].aoa_az_rad, pb[i].aoa_az_rad);
        EXPECT_EQ(pa[i].order, pb[i].order);
      }
    }
  }
}

TEST(DiffuseScattering, OffLeavesEveryPathUnchanged) {
  ImageMethodTracerOptions defaults;
  ImageMethodTracerOptions off;  // every new knob moved, the two switches off
  off.tile_size_m = 0.5;
  off.diffuse_two_hop = false;
  off.diffuse_min_gain_db = -120.0;
  off.diffuse_max_paths = 3;
  off.ground_scattering.s = 0.9;
  off.vehicle_scattering.s = 0.9;
  off.diffraction_min_gain_db = -100.0;
  off.diffraction_max_paths = 2;
  ImageMethodTracer a(canyon(), radio::BsArray{}, radio::EgoArrayLayout{}, defaults);
  ImageMethodTracer b(canyon(), radio::BsArray{}, radio::EgoArrayLayout{}, off);
  PathSet pa, pb;
  a.paths(canyonSnapshot(130.0), &pa);
  b.paths(canyonSnapshot(130.0), &pb);
  for (int k = 0; k < radio::kNumEgoArrays; ++k) {
    const auto& x = pa[static_cast<std::size_t>(k)];
    const auto& y = pb[static_cast<std::size_t>(k)];
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].gain, y[i].gain);
      EXPECT_EQ(x[i].delay_s, y[i].delay_s);
      for (int j = 0; j < x[i].order; ++j)
        EXPECT_EQ(y[i].interactions[static_cast<std::size_t>(j)].mechanism,
                  InteractionKind::kReflection);
    }
  }
}

TEST(DiffuseScattering, OptionsAreValidated) {
  std::string why;
  ImageMethodTracerOptions o;
  o.tile_size_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("tile_size_m"), std::string::npos) << why;
  o = {};
  o.diffuse_min_gain_db = 3.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("diffuse_min_gain_db"), std::string::npos) << why;
  o = {};
  o.diffraction_max_paths = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("diffraction_max_paths"), std::string::npos) << why;
  o = {};
  o.vehicle_scattering.s = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("vehicle_scattering.scattering_s"), std::string::npos) << why;
  EXPECT_THROW(ImageMethodTracer(Scene(), radio::BsArray{}, radio::EgoArrayLayout{}, o),
               std::invalid_argument);
}

}  // namespace
}  // namespace canyon::channel
