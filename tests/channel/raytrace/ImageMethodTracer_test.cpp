// The image-method tracer on tiny scenes with closed-form answers: one wall, the ground (two-ray
// model), reciprocity, a blocking truck, the element pattern, and the options' validation.
#include "channel/raytrace/ImageMethodTracer.h"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"

namespace canyon::channel {
namespace {

constexpr double kC = kSpeedOfLight_mps;
constexpr double kLambda = kC / 73e9;

Building box(const std::string& id, double x0, double y0, double x1, double y1, double h,
             MaterialId material = MaterialId::kConcrete) {
  Building b;
  b.id = id;
  b.footprint_world_m = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  b.height_m = h;
  b.material = material;
  return b;
}

// All four arrays at one point (the vehicle centre) at `height`, facing front/back/right/left.
radio::EgoArrayLayout pointLayout(double height) {
  radio::EgoArrayLayout layout;
  for (radio::RoofArray& a : layout.arrays) a.offset_vehicle_m.setZero();
  layout.height_m = height;
  return layout;
}

radio::BsArray bsAt(const Eigen::Vector3d& p) {
  radio::BsArray bs;
  bs.position_world_m = p;
  return bs;
}

TrafficSnapshot egoAt(double x, double y, double heading = 0.0) {
  TrafficSnapshot s;
  s.ego.center_world_m = Eigen::Vector2d(x, y);
  s.ego.heading_rad = heading;
  return s;
}

ImageMethodTracerOptions isotropic(int order) {
  ImageMethodTracerOptions o;
  o.max_order = order;
  o.bs_pattern = ElementPattern::kIsotropic;
  o.ego_pattern = ElementPattern::kIsotropic;
  o.num_threads = 1;
  return o;
}

std::complex<double> etaOf(double a, double c, double d) {  // Table 3 row with b = 0 at 73 GHz
  return {a, -17.98 * c * std::pow(73.0, d) / 73.0};
}

// Gain divided by its free-space part: the product of polarisation/Fresnel factors.
std::complex<double> reflectionFactor(const Path& p) {
  const double length = p.delay_s * kC;
  const std::complex<double> free_space =
      kLambda / (4.0 * kPi * length) * std::polar(1.0, -2.0 * kPi * length / kLambda);
  return p.gain / free_space;
}

const Path* findOrder(const std::vector<Path>& paths, int order) {
  for (const Path& p : paths)
    if (p.order == order) return &p;
  return nullptr;
}

Eigen::Vector3d direction(double az, double el) {
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

// ---- one large wall --------------------------------------------------------------------------

TEST(ImageMethodTracer, OneWallFirstOrderGeometry) {
  Scene scene;
  scene.addBuilding(box("wall", -50, 10, 50, 20, 30));  // south face: plane y = 10, normal -y
  ImageMethodTracerOptions o = isotropic(1);
  o.reflect_off_ground = false;
  const Eigen::Vector3d tx(-10, 0, 5), rx(20, 2, 3);
  ImageMethodTracer tracer(scene, bsAt(tx), pointLayout(rx.z()), o);
  PathSet out;
  tracer.paths(egoAt(rx.x(), rx.y()), &out);
  ASSERT_EQ(out[0].size(), 2u);
  const Path* los = findOrder(out[0], 0);
  const Path* refl = findOrder(out[0], 1);
  ASSERT_TRUE(los && refl);
  EXPECT_NEAR(los->delay_s, (rx - tx).norm() / kC, 1e-18);

  const Eigen::Vector3d image(-10, 20, 5);  // tx mirrored in y = 10
  EXPECT_NEAR(refl->delay_s, (image - rx).norm() / kC, 1e-18);
  const Eigen::Vector3d p = refl->interactions[0].point_world_m;
  EXPECT_EQ(refl->interactions[0].kind, SurfaceKind::kBuilding);
  EXPECT_NEAR(p.y(), 10.0, 1e-12);                                    // on the wall's plane
  EXPECT_TRUE(p.x() > -50 && p.x() < 50 && p.z() > 0 && p.z() < 30);  // inside the face
  // Specular: d_out = d_in - 2 (d_in . n) n, i.e. equal incidence and reflection angles.
  const Eigen::Vector3d n(0, -1, 0);
  const Eigen::Vector3d d_in = (p - tx).normalized(), d_out = (rx - p).normalized();
  EXPECT_NEAR((d_out - (d_in - 2.0 * d_in.dot(n) * n)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::acos(-d_in.dot(n)), std::acos(d_out.dot(n)), 1e-12);
  // Angles: AoD along the first segment, AoA from the array back along the last one.
  EXPECT_NEAR((direction(refl->aod_az_rad, refl->aod_el_rad) - d_in).norm(), 0.0, 1e-12);
  EXPECT_NEAR((direction(refl->aoa_az_rad, refl->aoa_el_rad) + d_out).norm(), 0.0, 1e-12);
  EXPECT_NEAR((direction(los->aod_az_rad, los->aod_el_rad) - (rx - tx).normalized()).norm(), 0,
              1e-12);
  EXPECT_NEAR((direction(los->aoa_az_rad, los->aoa_el_rad) - (tx - rx).normalized()).norm(), 0,
              1e-12);
  // Stronger first.
  EXPECT_GE(std::norm(out[0][0].gain), std::norm(out[0][1].gain));
}

TEST(ImageMethodTracer, OneWallFresnelMatchesClosedForm) {
  // Horizontal path (both ends at 5 m): the vertical E-field is perpendicular to the plane of
  // incidence of the vertical wall, so the path carries Gamma_TE exactly.
  for (MaterialId m : {MaterialId::kConcrete, MaterialId::kGlass}) {
    Scene scene;
    scene.addBuilding(box("wall", -50, 10, 50, 20, 30, m));
    ImageMethodTracerOptions o = isotropic(1);
    o.reflect_off_ground = false;
    const Eigen::Vector3d tx(-10, 0, 5), rx(20, 2, 5);
    ImageMethodTracer tracer(scene, bsAt(tx), pointLayout(rx.z()), o);
    PathSet out;
    tracer.paths(egoAt(rx.x(), rx.y()), &out);
    const Path* refl = findOrder(out[0], 1);
    ASSERT_TRUE(refl);
    const std::complex<double> eta =
        m == MaterialId::kConcrete ? etaOf(5.24, 0.0462, 0.7822) : etaOf(6.31, 0.0036, 1.3394);
    // Incidence angle from the normal: cos = (distance of tx and rx to the wall) / path length.
    const double cos_t = (10.0 + 8.0) / (refl->delay_s * kC);
    const double sin2 = 1.0 - cos_t * cos_t;
    const std::complex<double> gamma_te =
        (cos_t - std::sqrt(eta - sin2)) / (cos_t + std::sqrt(eta - sin2));
    EXPECT_NEAR(std::abs(reflectionFactor(*refl) - gamma_te), 0.0, 1e-9);
    // LOS magnitude is free space.
    const Path* los = findOrder(out[0], 0);
    EXPECT_NEAR(std::abs(los->gain), kLambda / (4 * kPi * (rx - tx).norm()), 1e-15);
  }
}

TEST(ImageMethodTracer, ReflectionPointOutsideTheFaceIsNoPath) {
  Scene scene;
  scene.addBuilding(box("short_wall", 30, 10, 32, 20, 30));  // too far along x for the path
  ImageMethodTracerOptions o = isotropic(1);
  o.reflect_off_ground = false;
  ImageMethodTracer tracer(scene, bsAt({-10, 0, 5}), pointLayout(5), o);
  PathSet out;
  tracer.paths(egoAt(0, 2), &out);
  EXPECT_EQ(out[0].size(), 1u);  // LOS only
}

// ---- ground only: the two-ray model -----------------------------------------------------------

TEST(ImageMethodTracer, GroundTwoRayModel) {
  struct Case {
    MaterialId material;
    bool extrapolate;
    std::complex<double> eta;
  };
  const std::vector<Case> cases = {
      {MaterialId::kConcrete, false, etaOf(5.24, 0.0462, 0.7822)},
      {MaterialId::kMediumDryGround,
       true,
       {15.0 * std::pow(73.0, -0.1), -17.98 * 0.035 * std::pow(73.0, 1.63) / 73.0}}};
  for (const Case& c : cases) {
    const double ht = 5.0, hr = 1.6;
    const Eigen::Vector3d tx(0, 0, ht);
    const Eigen::Vector2d rx_xy(30, 25);
    const double d = rx_xy.norm();
    ImageMethodTracerOptions o = isotropic(1);
    o.ground_material = c.material;
    o.extrapolate_materials = c.extrapolate;
    ImageMethodTracer tracer(Scene(), bsAt(tx), pointLayout(hr), o);
    PathSet out;
    tracer.paths(egoAt(rx_xy.x(), rx_xy.y()), &out);
    ASSERT_EQ(out[0].size(), 2u);
    const Path* los = findOrder(out[0], 0);
    const Path* gnd = findOrder(out[0], 1);
    ASSERT_TRUE(los && gnd);
    const double d_los = std::sqrt(d * d + (ht - hr) * (ht - hr));
    EXPECT_NEAR(los->delay_s, d_los / kC, 1e-18);
    EXPECT_NEAR(std::abs(los->gain), kLambda / (4.0 * kPi * d_los), 1e-15);
    EXPECT_NEAR(std::abs(reflectionFactor(*los) - 1.0), 0.0, 1e-9);
    EXPECT_NEAR(gnd->delay_s, std::sqrt(d * d + (ht + hr) * (ht + hr)) / kC, 1e-18);
    EXPECT_EQ(gnd->interactions[0].kind, SurfaceKind::kGround);
    EXPECT_NEAR(gnd->interactions[0].point_world_m.z(), 0.0, 1e-12);
    EXPECT_NEAR(gnd->interactions[0].point_world_m.head<2>().norm(), d * ht / (ht + hr), 1e-9);
    // Vertical polarisation over the ground: the classic two-ray coefficient at grazing
    // angle psi, (eps sin psi - sqrt(eps - cos^2 psi)) / (eps sin psi + sqrt(eps - cos^2 psi)).
    const double psi = std::atan2(ht + hr, d);
    const std::complex<double> eps = c.eta;
    const std::complex<double> root = std::sqrt(eps - std::cos(psi) * std::cos(psi));
    const std::complex<double> gamma_v =
        (eps * std::sin(psi) - root) / (eps * std::sin(psi) + root);
    EXPECT_NEAR(std::abs(reflectionFactor(*gnd) - gamma_v), 0.0, 1e-9);
    EXPECT_NEAR(gnd->aod_el_rad, -psi, 1e-12);
    EXPECT_NEAR(gnd->aoa_el_rad, -psi, 1e-12);
  }
}

// ---- reciprocity ----------------------------------------------------------------------------

TEST(ImageMethodTracer, ReciprocitySwapsAnglesAndKeepsDelaysAndGains) {
  Scene scene;
  scene.addBuilding(box("south", -20, -20, 60, -12, 25));
  scene.addBuilding(box("north", -20, 9, 25, 30, 18, MaterialId::kGlass));
  scene.addBuilding(box("north2", 29, 9, 60, 30, 30, MaterialId::kBrick));
  const Eigen::Vector3d a(10, -8, 5), b(35, 3, 1.6);
  ImageMethodTracerOptions o = isotropic(2);
  o.carrier_hz = 28e9;  // brick is given up to 40 GHz
  PathSet ab, ba;
  ImageMethodTracer(scene, bsAt(a), pointLayout(b.z()), o).paths(egoAt(b.x(), b.y()), &ab);
  ImageMethodTracer(scene, bsAt(b), pointLayout(a.z()), o).paths(egoAt(a.x(), a.y()), &ba);
  ASSERT_GE(ab[0].size(), 6u);
  ASSERT_EQ(ab[0].size(), ba[0].size());
  int second_order = 0;
  for (const Path& p : ab[0]) second_order += p.order == 2 ? 1 : 0;
  EXPECT_GE(second_order, 1);
  for (const Path& p : ab[0]) {
    const Path* q = nullptr;
    for (const Path& cand : ba[0])
      if (cand.order == p.order && std::abs(cand.delay_s - p.delay_s) < 1e-15) q = &cand;
    ASSERT_TRUE(q) << "order " << p.order << " delay " << p.delay_s;
    EXPECT_NEAR(std::abs(q->gain - p.gain), 0.0, 1e-9 * std::abs(p.gain));
    EXPECT_NEAR(std::remainder(q->aod_az_rad - p.aoa_az_rad, 2 * kPi), 0.0, 1e-9);
    EXPECT_NEAR(q->aod_el_rad, p.aoa_el_rad, 1e-9);
    EXPECT_NEAR(std::remainder(q->aoa_az_rad - p.aod_az_rad, 2 * kPi), 0.0, 1e-9);
    EXPECT_NEAR(q->aoa_el_rad, p.aod_el_rad, 1e-9);
    // The same surfaces, visited in reverse order.
    for (int i = 0; i < p.order; ++i)
      EXPECT_EQ(p.interactions[static_cast<std::size_t>(i)].surface_id,
                q->interactions[static_cast<std::size_t>(p.order - 1 - i)].surface_id);
  }
}

// ---- a truck on the LOS -----------------------------------------------------------------------

// Independent segment / oriented box test: slabs in the box's own frame.
bool segmentCrossesBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const VehicleBox& v) {
  const double c = std::cos(v.heading_rad), s = std::sin(v.heading_rad);
  auto local = [&](const Eigen::Vector3d& p) {
    const double dx = p.x() - v.center_world_m.x(), dy = p.y() - v.center_world_m.y();
    return Eigen::Vector3d(c * dx + s * dy, -s * dx + c * dy, p.z());
  };
  const Eigen::Vector3d la = local(a), d = local(b) - la;
  const Eigen::Vector3d lo(-v.length_m / 2, -v.width_m / 2, 0.0),
      hi(v.length_m / 2, v.width_m / 2, v.height_m);
  double t0 = 1e-6, t1 = 1.0 - 1e-6;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (la[k] <= lo[k] || la[k] >= hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - la[k]) / d[k], tb = (hi[k] - la[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

bool pathCrossesBox(const Path& p, const Eigen::Vector3d& tx, const Eigen::Vector3d& rx,
                    const VehicleBox& v) {
  Eigen::Vector3d prev = tx;
  for (int i = 0; i <= p.order; ++i) {
    const Eigen::Vector3d next =
        i < p.order ? p.interactions[static_cast<std::size_t>(i)].point_world_m : rx;
    if (segmentCrossesBox(prev, next, v)) return true;
    prev = next;
  }
  return false;
}

TEST(ImageMethodTracer, TruckOnTheLosRemovesItAndKeepsTheOthers) {
  Scene scene;
  scene.addBuilding(box("north", -20, 10, 80, 30, 20));
  scene.addBuilding(box("south", -20, -30, 80, -10, 20, MaterialId::kGlass));
  const Eigen::Vector3d tx(0, 0, 2.5), rx(40, 0, 1.6);
  ImageMethodTracerOptions o = isotropic(2);
  ImageMethodTracer tracer(scene, bsAt(tx), pointLayout(rx.z()), o);
  PathSet free_paths, with_truck;
  TrafficSnapshot snap = egoAt(rx.x(), rx.y());
  tracer.paths(snap, &free_paths);
  ASSERT_TRUE(findOrder(free_paths[0], 0));

  VehicleBox truck;
  truck.id = "truck";
  truck.type = "truck";
  truck.center_world_m = Eigen::Vector2d(20, 0.3);
  truck.heading_rad = 0.05;
  truck.length_m = 13;
  truck.width_m = 2.6;
  truck.height_m = 3;
  snap.others.push_back(truck);
  tracer.paths(snap, &with_truck);
  EXPECT_FALSE(findOrder(with_truck[0], 0)) << "the LOS goes through the truck";
  int kept = 0, removed = 0;
  for (const Path& p : free_paths[0]) {
    bool present = false;
    for (const Path& q : with_truck[0])
      present |= q.order == p.order && std::abs(q.delay_s - p.delay_s) < 1e-15 &&
                 std::abs(q.gain - p.gain) < 1e-12 * std::abs(p.gain);
    if (pathCrossesBox(p, tx, rx, truck)) {
      EXPECT_FALSE(present) << "a path through the truck survived, order " << p.order;
      ++removed;
    } else {
      EXPECT_TRUE(present) << "a path clear of the truck was lost, order " << p.order;
      ++kept;
    }
  }
  EXPECT_GE(removed, 2);  // LOS and the ground bounce
  EXPECT_GE(kept, 2);     // wall bounces pass beside it
  // Whatever is new bounces off the truck.
  for (const Path& q : with_truck[0]) {
    bool old = false;
    for (const Path& p : free_paths[0]) old |= std::abs(q.delay_s - p.delay_s) < 1e-15;
    if (old) continue;
    bool touches = false;
    for (int i = 0; i < q.order; ++i)
      touches |= q.interactions[static_cast<std::size_t>(i)].kind == SurfaceKind::kVehicle;
    EXPECT_TRUE(touches);
  }
}

// ---- element pattern ------------------------------------------------------------------------

TEST(ImageMethodTracer, PathFromBehindIsWeakerByTheFrontBackRatio) {
  ImageMethodTracerOptions o = isotropic(0);
  o.ego_pattern = ElementPattern::k3gpp38901;
  ImageMethodTracer tracer(Scene(), bsAt({0, 0, 1.6}), pointLayout(1.6), o);
  PathSet out;
  tracer.paths(egoAt(10, 0), &out);  // LOS arrives from -x: behind "front", ahead of "back"
  ASSERT_EQ(out[0].size(), 1u);
  ASSERT_EQ(out[1].size(), 1u);
  const double front_db = 10 * std::log10(std::norm(out[0][0].gain));
  const double back_db = 10 * std::log10(std::norm(out[1][0].gain));
  EXPECT_NEAR(back_db - front_db, 30.0, 1e-9);
  EXPECT_NEAR(back_db, 20 * std::log10(kLambda / (4 * kPi * 10.0)) + 8.0, 1e-9);
  // Sideways arrays: 12 (90/65)^2 dB below the peak.
  const double right_db = 10 * std::log10(std::norm(out[2][0].gain));
  EXPECT_NEAR(back_db - right_db, 12.0 * std::pow(90.0 / 65.0, 2), 1e-9);
  // The heading turns the arrays: facing -x, the front array now looks at the BS.
  tracer.paths(egoAt(10, 0, kPi), &out);
  EXPECT_NEAR(10 * std::log10(std::norm(out[0][0].gain)), back_db, 1e-9);
}

// Elements on the body: the LOS and ground bounce from behind an array are gone (front, at
// 174 deg; left, at 96 deg), those in front are the free element's (back at 6 deg, right at 84).
TEST(ImageMethodTracer, OnBodyElementsReceiveNothingFromBehind) {
  ImageMethodTracerOptions o = isotropic(1);  // LOS and the ground bounce
  o.ego_pattern = ElementPattern::k3gpp38901OnBody;
  ImageMethodTracer on_body(Scene(), bsAt({0, -1, 1.6}), pointLayout(1.6), o);
  o.ego_pattern = ElementPattern::k3gpp38901;
  ImageMethodTracer free(Scene(), bsAt({0, -1, 1.6}), pointLayout(1.6), o);
  PathSet a, b;
  on_body.paths(egoAt(10, 0), &a);
  free.paths(egoAt(10, 0), &b);
  EXPECT_TRUE(a[0].empty()) << "front array: both paths arrive from behind";
  EXPECT_TRUE(a[3].empty()) << "left array: both paths arrive from behind";
  EXPECT_EQ(b[0].size(), 2u);
  EXPECT_EQ(b[3].size(), 2u);
  for (std::size_t array : {1u, 2u}) {
    ASSERT_EQ(a[array].size(), 2u) << array;
    for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(a[array][i].gain, b[array][i].gain);
  }
}

// The ego's body (5 x 2 x 1.6 m, the arrays on its outline at 1.6 m): a BS to the right below
// the roof puts the left array's LOS through the body (blocked); a BS above the roof plane
// leaves it (the ray rises over the roof). The right array, facing the BS, keeps its LOS in
// both; the body has no faces of its own (no new reflections).
TEST(ImageMethodTracer, EgoBodyBlocksRaysThroughItself) {
  ImageMethodTracerOptions o = isotropic(0);
  radio::EgoArrayLayout layout;  // front (2.5, 0), back (-2.5, 0), right (0, -1), left (0, 1)
  for (double bs_z : {1.0, 5.0}) {
    o.ego_body = false;
    ImageMethodTracer without(Scene(), bsAt({0, -20, bs_z}), layout, o);
    o.ego_body = true;
    ImageMethodTracer with(Scene(), bsAt({0, -20, bs_z}), layout, o);
    PathSet a, b;
    without.paths(egoAt(0, 0), &a);
    with.paths(egoAt(0, 0), &b);
    ASSERT_EQ(a[3].size(), 1u);
    EXPECT_EQ(b[3].size(), bs_z < 1.6 ? 0u : 1u) << "left array, BS at z = " << bs_z;
    ASSERT_EQ(b[2].size(), 1u);
    EXPECT_EQ(b[2][0].gain, a[2][0].gain);
    // Front and back arrays (on the body's ends) see the BS at 97 deg, across the body's end:
    // through it when the BS is below the roof, over it when above.
    EXPECT_EQ(b[0].size(), bs_z < 1.6 ? 0u : 1u);
    EXPECT_EQ(b[1].size(), bs_z < 1.6 ? 0u : 1u);
  }
  // The ground bounce to the left array reflects at y = -20 + 21 * 5 / 6.6 = -4.09 m (BS at
  // 5 m); its second leg rises to the array and is at 1.6 * 3.09 / 5.09 = 0.97 m where it
  // meets the body's right side (y = -1): through the body, blocked.
  o = isotropic(1);
  o.ego_body = true;
  ImageMethodTracer with(Scene(), bsAt({0, -20, 5.0}), layout, o);
  PathSet b;
  with.paths(egoAt(0, 0), &b);
  EXPECT_TRUE(findOrder(b[3], 0));
  EXPECT_FALSE(findOrder(b[3], 1)) << "the ground bounce reaches the left array through the body";
  EXPECT_TRUE(findOrder(b[2], 1)) << "the right array's ground bounce is clear of the body";
  // An array inside the body is refused, naming the array.
  o.ego_length_m = 6.0;
  o.ego_height_m = 2.0;
  try {
    ImageMethodTracer bad(Scene(), bsAt({0, -20, 5.0}), layout, o);
    ADD_FAILURE() << "an array inside the body was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'front'"), std::string::npos) << e.what();
  }
}

TEST(ImageMethodTracer, BsPatternUsesItsBoresight) {
  ImageMethodTracerOptions o = isotropic(0);
  o.bs_pattern = ElementPattern::k3gpp38901;
  radio::BsArray bs = bsAt({0, 0, 1.6});
  bs.boresight_az_world_rad = kPi / 2;  // faces +y
  ImageMethodTracer tracer(Scene(), bs, pointLayout(1.6), o);
  PathSet ahead, behind;
  tracer.paths(egoAt(0, 10), &ahead);
  tracer.paths(egoAt(0, -10), &behind);
  EXPECT_NEAR(10 * std::log10(std::norm(ahead[0][0].gain) / std::norm(behind[0][0].gain)), 30.0,
              1e-9);
}

// ---- options --------------------------------------------------------------------------------

TEST(ImageMethodTracerOptions, IsValidNamesTheField) {
  std::string why;
  EXPECT_TRUE(ImageMethodTracerOptions{}.IsValid(&why)) << why;
  auto bad = [](ImageMethodTracerOptions o, const std::string& field) {
    std::string reason;
    EXPECT_FALSE(o.IsValid(&reason)) << field;
    EXPECT_NE(reason.find(field), std::string::npos) << reason;
    return reason;
  };
  ImageMethodTracerOptions o;
  o.max_order = 4;
  EXPECT_NE(bad(o, "max_order").find("[0, 3]"), std::string::npos);
  o = {};
  o.max_order = -1;
  bad(o, "max_order");
  o = {};
  o.carrier_hz = -1;
  bad(o, "carrier_hz");
  o = {};
  o.carrier_hz = std::nan("");
  bad(o, "carrier_hz");
  o = {};
  o.num_threads = -2;
  bad(o, "num_threads");
  o = {};
  o.min_path_gain_db = std::nan("");
  bad(o, "min_path_gain_db");
  o = {};
  o.ground_material = MaterialId::kWetGround;  // Table 3: 1-10 GHz only
  EXPECT_NE(bad(o, "ground_material").find("wet_ground"), std::string::npos);
  o.extrapolate_materials = true;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o = {};
  o.carrier_hz = 150e9;  // concrete: up to 100 GHz
  bad(o, "ground_material");
  o.reflect_off_ground = false;
  o.reflect_off_vehicles = false;
  EXPECT_TRUE(o.IsValid(&why)) << why;

  Scene scene;
  scene.addBuilding(box("brick_house", 0, 0, 10, 10, 10, MaterialId::kBrick));
  o = {};
  EXPECT_FALSE(o.IsValidFor(scene, &why));
  EXPECT_NE(why.find("brick_house"), std::string::npos) << why;
  EXPECT_THROW(ImageMethodTracer(scene, radio::BsArray{}, radio::EgoArrayLayout{}, o),
               std::invalid_argument);
}

TEST(ImageMethodTracer, MinPathGainDropsWeakPaths) {
  Scene scene;
  scene.addBuilding(box("wall", -50, 10, 50, 20, 30));
  ImageMethodTracerOptions o = isotropic(2);
  ImageMethodTracer all(scene, bsAt({-10, 0, 5}), pointLayout(1.6), o);
  PathSet out_all, out_strong;
  all.paths(egoAt(20, 2), &out_all);
  ASSERT_GE(out_all[0].size(), 3u);
  const double threshold_db = 20 * std::log10(std::abs(out_all[0][1].gain)) - 1e-6;
  o.min_path_gain_db = threshold_db;
  ImageMethodTracer strong(scene, bsAt({-10, 0, 5}), pointLayout(1.6), o);
  strong.paths(egoAt(20, 2), &out_strong);
  EXPECT_EQ(out_strong[0].size(), 2u);
}

TEST(ImageMethodTracer, OrderZeroAndDisabledReflectors) {
  Scene scene;
  scene.addBuilding(box("wall", -50, 10, 50, 20, 30));
  ImageMethodTracerOptions o = isotropic(0);
  PathSet out;
  ImageMethodTracer(scene, bsAt({-10, 0, 5}), pointLayout(1.6), o).paths(egoAt(20, 2), &out);
  EXPECT_EQ(out[0].size(), 1u);
  o = isotropic(1);
  o.reflect_off_buildings = false;
  ImageMethodTracer(scene, bsAt({-10, 0, 5}), pointLayout(1.6), o).paths(egoAt(20, 2), &out);
  ASSERT_EQ(out[0].size(), 2u);  // LOS + ground
  EXPECT_TRUE(findOrder(out[0], 1)->interactions[0].kind == SurfaceKind::kGround);
}

}  // namespace
}  // namespace canyon::channel
