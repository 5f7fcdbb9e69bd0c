// The tracer in the default scenario (canyon buildings, BS at (120, -21, 5), ego on the 60 km/h
// lane) with synthetic traffic, checked against independent computations: building crossings
// by sampling, the LOS distance as a lower bound on delay, power falling with order, thread
// independence, and an exhaustive (unpruned) image-method enumeration.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"
#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/SceneLoader.h"
#include "channel/sources/SyntheticTraffic.h"

namespace canyon::channel {
namespace {

const std::string kCanyon =
    std::string(CANYON_SOURCE_DIR) + "/scenarios/urban_canyon/canyon.poly.xml";

TrafficSnapshot canyonSnapshot(double ego_x, int vehicles, std::uint32_t seed) {
  SyntheticTrafficOptions traffic;
  traffic.num_vehicles = vehicles;
  traffic.seed = seed;
  EgoPose ego;
  ego.center_world_m = Eigen::Vector2d(ego_x, -1.75);
  ego.heading_rad = 0.0;
  return makeSyntheticTraffic(traffic, ego);
}

std::vector<Eigen::Vector3d> pathPoints(const Path& p, const Eigen::Vector3d& tx,
                                        const Eigen::Vector3d& rx) {
  std::vector<Eigen::Vector3d> pts{tx};
  for (int i = 0; i < p.order; ++i)
    pts.push_back(p.interactions[static_cast<std::size_t>(i)].point_world_m);
  pts.push_back(rx);
  return pts;
}

// Crossing-number point-in-polygon, written independently of Scene.
bool insidePolygon(const std::vector<Eigen::Vector2d>& poly, double x, double y) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > y) != (poly[j].y() > y) &&
        x < (poly[j].x() - poly[i].x()) * (y - poly[i].y()) / (poly[j].y() - poly[i].y()) +
                poly[i].x())
      inside = !inside;
  }
  return inside;
}

// Whether a sample strictly inside the segment (more than 1 mm from its ends) lies more than
// 1 mm deep inside a building prism.
bool segmentEntersBuilding(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           const std::vector<Building>& buildings) {
  const double length = (b - a).norm();
  const int samples = std::max(200, static_cast<int>(length * 50));  // every 2 cm at most
  for (int s = 1; s < samples; ++s) {
    const double t = static_cast<double>(s) / samples;
    if (t * length < 1e-3 || (1 - t) * length < 1e-3) continue;
    const Eigen::Vector3d p = a + t * (b - a);
    for (const Building& bd : buildings) {
      if (p.z() >= bd.height_m - 1e-3 || p.z() <= 1e-3) continue;
      // 1 mm deep: inside at four offsets.
      bool deep = true;
      for (const Eigen::Vector2d& o : {Eigen::Vector2d(1e-3, 0), Eigen::Vector2d(-1e-3, 0),
                                       Eigen::Vector2d(0, 1e-3), Eigen::Vector2d(0, -1e-3)})
        deep &= insidePolygon(bd.footprint_world_m, p.x() + o.x(), p.y() + o.y());
      if (deep) return true;
    }
  }
  return false;
}

class Canyon : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scene_ = new Scene(loadScene(kCanyon)); }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
  }
  static Scene* scene_;
  radio::BsArray bs_;
  radio::EgoArrayLayout layout_;
};
Scene* Canyon::scene_ = nullptr;

TEST_F(Canyon, PathsAvoidBuildingsAndAreNoShorterThanLos) {
  ImageMethodTracerOptions o;
  o.num_threads = 1;
  ImageMethodTracer tracer(*scene_, bs_, layout_, o);
  std::array<double, kMaxReflectionOrder + 1> power_sum{};
  std::array<int, kMaxReflectionOrder + 1> count{};
  int total = 0;
  for (int k = 0; k < 6; ++k) {
    const TrafficSnapshot snap = canyonSnapshot(100.0 + 12.0 * k, 50, 10u + k);
    PathSet out;
    tracer.paths(snap, &out);
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const Eigen::Vector3d rx =
          layout_.worldPosition(a, snap.ego.center_world_m, snap.ego.heading_rad);
      const double los_delay = (rx - bs_.position_world_m).norm() / kSpeedOfLight_mps;
      const std::vector<Path>& paths = out[static_cast<std::size_t>(a)];
      for (std::size_t i = 0; i < paths.size(); ++i) {
        const Path& p = paths[i];
        ++total;
        EXPECT_GE(p.delay_s, los_delay * (1 - 1e-12));
        if (i > 0) {
          EXPECT_LE(std::norm(p.gain), std::norm(paths[i - 1].gain));  // sorted
        }
        const std::vector<Eigen::Vector3d> pts = pathPoints(p, bs_.position_world_m, rx);
        double length = 0.0;
        for (std::size_t s = 0; s + 1 < pts.size(); ++s) {
          length += (pts[s + 1] - pts[s]).norm();
          EXPECT_FALSE(segmentEntersBuilding(pts[s], pts[s + 1], scene_->buildings()))
              << "array " << a << " order " << p.order << " segment " << s;
        }
        EXPECT_NEAR(p.delay_s * kSpeedOfLight_mps, length, 1e-9);
        // The interactions name faces of the right kind, lying on them.
        for (int j = 0; j < p.order; ++j) {
          const Interaction& in = p.interactions[static_cast<std::size_t>(j)];
          ASSERT_GE(in.surface_id, 0);
          const Face& f = tracer.scene().faces()[static_cast<std::size_t>(in.surface_id)];
          EXPECT_EQ(f.kind, in.kind);
          EXPECT_NEAR(f.normal_world.dot(in.point_world_m), f.plane_offset_m, 1e-9);
        }
        power_sum[static_cast<std::size_t>(p.order)] += std::norm(p.gain);
        ++count[static_cast<std::size_t>(p.order)];
      }
    }
  }
  EXPECT_GT(total, 50);
  // Mean power falls with order.
  ASSERT_GT(count[0], 0);
  ASSERT_GT(count[1], 0);
  ASSERT_GT(count[2], 0);
  const double m0 = power_sum[0] / count[0], m1 = power_sum[1] / count[1],
               m2 = power_sum[2] / count[2];
  EXPECT_GT(m0, m1);
  EXPECT_GT(m1, m2);
}

TEST_F(Canyon, ResultsDoNotDependOnTheThreadCount) {
  const TrafficSnapshot snap = canyonSnapshot(130.0, 50, 3);
  PathSet reference;
  for (int threads : {1, 2, 4, 0}) {
    ImageMethodTracerOptions o;
    o.max_order = 3;
    o.num_threads = threads;
    ImageMethodTracer tracer(*scene_, bs_, layout_, o);
    PathSet out;
    tracer.paths(snap, &out);
    tracer.paths(snap, &out);  // a second step on reused buffers gives the same answer
    if (threads == 1) {
      reference = out;
      continue;
    }
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const std::vector<Path>& r = reference[static_cast<std::size_t>(a)];
      const std::vector<Path>& q = out[static_cast<std::size_t>(a)];
      ASSERT_EQ(r.size(), q.size());
      for (std::size_t i = 0; i < r.size(); ++i) {
        EXPECT_EQ(r[i].gain, q[i].gain);
        EXPECT_EQ(r[i].delay_s, q[i].delay_s);
        EXPECT_EQ(r[i].aoa_az_rad, q[i].aoa_az_rad);
        EXPECT_EQ(r[i].order, q[i].order);
      }
    }
  }
}

// ---- exhaustive reference: every face sequence, no pruning --------------------------------

struct RefPath {
  std::vector<int> faces;
  double length_m;
};

Eigen::Vector3d mirror(const Eigen::Vector3d& p, const Face& f) {
  return p - 2.0 * (f.normal_world.dot(p) - f.plane_offset_m) * f.normal_world;
}

void enumerate(const Scene& scene, const std::vector<int>& active, const Eigen::Vector3d& tx,
               const Eigen::Vector3d& rx, int max_order, std::vector<int>* seq,
               std::vector<RefPath>* out) {
  // Validate the current sequence.
  const int k = static_cast<int>(seq->size());
  std::vector<Eigen::Vector3d> images{tx};
  for (int f : *seq)
    images.push_back(mirror(images.back(), scene.faces()[static_cast<std::size_t>(f)]));
  std::vector<Eigen::Vector3d> pts(static_cast<std::size_t>(k) + 2);
  pts[0] = tx;
  pts[static_cast<std::size_t>(k) + 1] = rx;
  bool ok = true;
  Eigen::Vector3d target = rx;
  for (int i = k; i >= 1 && ok; --i) {
    const Face& f =
        scene.faces()[static_cast<std::size_t>((*seq)[static_cast<std::size_t>(i - 1)])];
    const Eigen::Vector3d& img = images[static_cast<std::size_t>(i)];
    const double den = f.normal_world.dot(target - img);
    if (std::abs(den) < 1e-300) {
      ok = false;
      break;
    }
    const double t = (f.plane_offset_m - f.normal_world.dot(img)) / den;
    if (!(t > 0 && t < 1)) ok = false;
    const Eigen::Vector3d p = img + t * (target - img);
    if (!scene.faceContains((*seq)[static_cast<std::size_t>(i - 1)], p, 1e-9)) ok = false;
    pts[static_cast<std::size_t>(i)] = p;
    target = p;
  }
  for (int i = 1; i <= k && ok; ++i) {
    const Face& f =
        scene.faces()[static_cast<std::size_t>((*seq)[static_cast<std::size_t>(i - 1)])];
    ok = f.normal_world.dot(pts[static_cast<std::size_t>(i) - 1]) - f.plane_offset_m > 1e-9 &&
         f.normal_world.dot(pts[static_cast<std::size_t>(i) + 1]) - f.plane_offset_m > 1e-9;
  }
  double length = 0;
  for (int s = 0; s <= k && ok; ++s) {
    const double l =
        (pts[static_cast<std::size_t>(s) + 1] - pts[static_cast<std::size_t>(s)]).norm();
    ok = l > 1e-6;
    length += l;
    const int fa = s > 0 ? (*seq)[static_cast<std::size_t>(s - 1)] : -1;
    const int fb = s < k ? (*seq)[static_cast<std::size_t>(s)] : -1;
    ok = ok && !scene.segmentBlocked(pts[static_cast<std::size_t>(s)],
                                     pts[static_cast<std::size_t>(s) + 1], fa, fb);
  }
  if (ok) out->push_back({*seq, length});
  if (k == max_order) return;
  for (int f : active) {
    if (!seq->empty() && seq->back() == f) continue;
    seq->push_back(f);
    enumerate(scene, active, tx, rx, max_order, seq, out);
    seq->pop_back();
  }
}

void expectSameAsExhaustive(const Scene& static_scene, const TrafficSnapshot& snap, int order) {
  radio::BsArray bs;
  radio::EgoArrayLayout layout;
  ImageMethodTracerOptions o;
  o.max_order = order;
  o.num_threads = 1;
  ImageMethodTracer tracer(static_scene, bs, layout, o);
  PathSet out;
  tracer.paths(snap, &out);
  const Scene& scene = tracer.scene();  // with the snapshot's vehicles
  std::vector<int> active;
  for (int f = 0; f < static_cast<int>(scene.faces().size()); ++f) active.push_back(f);
  int compared = 0;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const Eigen::Vector3d rx =
        layout.worldPosition(a, snap.ego.center_world_m, snap.ego.heading_rad);
    std::vector<RefPath> ref;
    std::vector<int> seq;
    enumerate(scene, active, bs.position_world_m, rx, order, &seq, &ref);
    std::map<std::vector<int>, double> traced;
    for (const Path& p : out[static_cast<std::size_t>(a)]) {
      std::vector<int> faces;
      for (int i = 0; i < p.order; ++i)
        faces.push_back(p.interactions[static_cast<std::size_t>(i)].surface_id);
      traced[faces] = p.delay_s * kSpeedOfLight_mps;
    }
    EXPECT_EQ(traced.size(), ref.size()) << "array " << a;
    for (const RefPath& r : ref) {
      const auto it = traced.find(r.faces);
      ASSERT_NE(it, traced.end()) << "array " << a << ": the tracer missed a path of order "
                                  << r.faces.size();
      EXPECT_NEAR(it->second, r.length_m, 1e-9);
      ++compared;
    }
  }
  EXPECT_GT(compared, 4 * order);
}

TEST_F(Canyon, PruningLosesNoPathOrderTwo) {
  for (int k = 0; k < 3; ++k)
    expectSameAsExhaustive(*scene_, canyonSnapshot(105.0 + 20.0 * k, 50, 20u + k), 2);
}

TEST_F(Canyon, PruningLosesNoPathOrderThree) {
  expectSameAsExhaustive(*scene_, canyonSnapshot(127.0, 8, 5), 3);
}

}  // namespace
}  // namespace canyon::channel
