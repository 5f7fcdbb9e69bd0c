// UTD edge diffraction against closed forms: the Fresnel integrals (tables), the transition
// function's limits, the perfectly conducting half-plane and right-angle wedge far from the
// shadow boundaries (Keller's GTD coefficients), the diffracted path's spreading factor, the
// Keller-cone point's equal angles, and the continuity of LOS + diffracted field across the
// incident shadow boundary.
#include "channel/raytrace/EdgeDiffraction.h"

#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "channel/radio/Constants.h"
#include "channel/raytrace/ImageMethodTracer.h"

namespace canyon::channel {
namespace {

using cd = std::complex<double>;
constexpr double kLambda = kSpeedOfLight_mps / 73e9;
constexpr double kK = 2.0 * kPi / kLambda;

TEST(EdgeDiffraction, FresnelIntegralsMatchTables) {
  // Abramowitz and Stegun, Table 7.7 (values to 12 digits).
  const struct {
    double x, c, s;
  } table[] = {{0.5, 0.492344225871, 0.064732432860}, {1.0, 0.779893400377, 0.438259147390},
               {1.4, 0.543095783546, 0.713525077363}, {1.6, 0.365461683440, 0.638887683509},
               {2.0, 0.488253406075, 0.343415678364}, {3.0, 0.605720789298, 0.496312998967},
               {5.0, 0.563631188704, 0.499191381917}, {10.0, 0.499898694206, 0.468169978585}};
  for (const auto& row : table) {
    double c = 0.0, s = 0.0;
    fresnelIntegrals(row.x, &c, &s);
    EXPECT_NEAR(c, row.c, 1e-11) << row.x;
    EXPECT_NEAR(s, row.s, 1e-11) << row.x;
    fresnelIntegrals(-row.x, &c, &s);  // odd functions
    EXPECT_NEAR(c, -row.c, 1e-11) << row.x;
  }
}

TEST(EdgeDiffraction, TransitionFunctionLimits) {
  // Large x: F = 1 + j / (2x) - 3 / (4 x^2) + ...
  for (double x : {50.0, 500.0, 9999.0}) {
    const cd f = utdTransition(x);
    EXPECT_NEAR(std::abs(f - cd(1.0 - 0.75 / (x * x), 0.5 / x)), 0.0, 20.0 / (x * x * x)) << x;
  }
  // Small x: F = sqrt(pi x) exp(j (pi/4 + x)) (1 + O(sqrt x)).
  for (double x : {1e-6, 1e-4}) {
    const cd f = utdTransition(x);
    const cd expected = std::sqrt(kPi * x) * std::polar(1.0, 0.25 * kPi + x);
    EXPECT_NEAR(std::abs(f / expected - 1.0), 0.0, 3.0 * std::sqrt(x)) << x;
  }
  // Continuous where the evaluation switches to the asymptotic series.
  EXPECT_NEAR(std::abs(utdTransition(1e4 * (1 - 1e-12)) - utdTransition(1e4 * (1 + 1e-12))), 0.0,
              1e-10);
}

// Keller's GTD coefficient of a perfectly conducting wedge (exterior angle n pi), valid away
// from the shadow and reflection boundaries:
//   D = exp(-j pi/4) sin(pi/n) / (n sqrt(2 pi k) sin beta0)
//       [1 / (cos(pi/n) - cos((phi - phi')/n)) -+ 1 / (cos(pi/n) - cos((phi + phi')/n))].
void kellerWedge(double n, double phi, double phi_p, double sin_beta0, cd* soft, cd* hard) {
  const cd scale = std::polar(1.0, -0.25 * kPi) * std::sin(kPi / n) /
                   (n * std::sqrt(2.0 * kPi * kK) * sin_beta0);
  const double a = 1.0 / (std::cos(kPi / n) - std::cos((phi - phi_p) / n));
  const double b = 1.0 / (std::cos(kPi / n) - std::cos((phi + phi_p) / n));
  *soft = scale * (a - b);
  *hard = scale * (a + b);
}

TEST(EdgeDiffraction, HalfPlaneAndRightAngleWedgeMatchKellerAwayFromBoundaries) {
  for (double n : {2.0, 1.5}) {
    for (double sin_beta0 : {1.0, 0.8}) {
      const double phi_p = degToRad(35.0);
      // Boundaries at pi -+ phi' (145 and 215 deg): stay 25 deg or more away from them.
      for (double phi_deg : {60.0, 110.0, 245.0, n == 2.0 ? 330.0 : 265.0}) {
        WedgeDiffraction w;
        w.n = n;
        w.phi_rad = degToRad(phi_deg);
        w.phi_p_rad = phi_p;
        w.sin_beta0 = sin_beta0;
        w.wavenumber_rpm = kK;
        w.distance_param_m = 1e4;  // k L ~ 1.5e7: F = 1 within 1e-6 away from the boundaries
        const UtdCoefficients d = utdWedgeCoefficients(w);
        cd soft, hard;
        kellerWedge(n, w.phi_rad, phi_p, sin_beta0, &soft, &hard);
        EXPECT_NEAR(std::abs(d.soft / soft - 1.0), 0.0, 1e-4) << n << " " << phi_deg;
        EXPECT_NEAR(std::abs(d.hard / hard - 1.0), 0.0, 1e-4) << n << " " << phi_deg;
      }
    }
  }
  // The half-plane's classic form: -exp(-j pi/4) / (2 sqrt(2 pi k)) [sec((phi - phi')/2) -+
  // sec((phi + phi')/2)].
  WedgeDiffraction w;
  w.n = 2.0;
  w.phi_rad = degToRad(100.0);
  w.phi_p_rad = degToRad(30.0);
  w.wavenumber_rpm = kK;
  w.distance_param_m = 1e4;
  const UtdCoefficients d = utdWedgeCoefficients(w);
  const cd scale = -std::polar(1.0, -0.25 * kPi) / (2.0 * std::sqrt(2.0 * kPi * kK));
  const double a = 1.0 / std::cos(0.5 * (w.phi_rad - w.phi_p_rad));
  const double b = 1.0 / std::cos(0.5 * (w.phi_rad + w.phi_p_rad));
  EXPECT_NEAR(std::abs(d.soft / (scale * (a - b)) - 1.0), 0.0, 1e-4);
  EXPECT_NEAR(std::abs(d.hard / (scale * (a + b)) - 1.0), 0.0, 1e-4);
}

TEST(EdgeDiffraction, KellerPointHasEqualAnglesWithTheEdge) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d s(u(rng), u(rng), u(rng)), r(u(rng), u(rng), u(rng));
    const Eigen::Vector3d a(u(rng), u(rng), u(rng));
    const Eigen::Vector3d e = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3d q = a + kellerPointParameter(s, r, a, e) * e;
    EXPECT_NEAR((q - s).normalized().dot(e), (r - q).normalized().dot(e), 1e-9);
    // And it is the shortest path over the edge's line.
    const double best = (q - s).norm() + (r - q).norm();
    for (double dt : {-1e-3, 1e-3})
      EXPECT_LT(best, (q + dt * e - s).norm() + (r - q - dt * e).norm());
  }
}

Building box(const std::string& id, double x0, double y0, double x1, double y1, double h,
             MaterialId material) {
  Building b;
  b.id = id;
  b.footprint_world_m = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  b.height_m = h;
  b.material = material;
  return b;
}

radio::BsArray bsAt(const Eigen::Vector3d& p) {
  radio::BsArray bs;
  bs.position_world_m = p;
  return bs;
}

// Around the corner at the origin of a 10 m box: face 0 is the west wall (x = 0, along +y),
// angles from +y toward -x: direction(phi) = (-sin phi, cos phi).
Eigen::Vector3d around(double phi_deg, double r, double z) {
  const double p = degToRad(phi_deg);
  return Eigen::Vector3d(-r * std::sin(p), r * std::cos(p), z);
}

TEST(EdgeDiffraction, PathGainIsTheCoefficientTimesTheSpreadingFactor) {
  Scene scene;
  scene.addBuilding(box("block", 0, 0, 10, 10, 100, MaterialId::kMetal));
  const double phi_p = 60.0, sp = 30.0, s = 20.0;
  const Eigen::Vector3d tx = around(phi_p, sp, 5.0);
  DiffractionSettings settings;
  settings.wavelength_m = kLambda;
  settings.bs_pattern = ElementPattern::kIsotropic;
  settings.ego_pattern = ElementPattern::kIsotropic;
  EdgeDiffractor diffractor(scene, bsAt(tx), settings,
                            [](const Face&, double) { return FresnelCoefficients{}; });
  const EdgeDiffractor::Edge* corner = nullptr;
  for (const EdgeDiffractor::Edge& e : diffractor.edges())
    if (e.dir.z() > 0.5 && e.start_m.head<2>().norm() < 1e-9) corner = &e;
  ASSERT_TRUE(corner);
  EXPECT_NEAR(corner->n, 1.5, 1e-12);
  for (double phi : {100.0, 180.0, 265.0}) {
    const Eigen::Vector3d rx = around(phi, s, 5.0);
    Path p;
    ASSERT_TRUE(diffractor.diffract(scene, *corner, rx, 0.0, &p)) << phi;
    EXPECT_EQ(p.interactions[0].mechanism, InteractionKind::kDiffraction);
    EXPECT_NEAR((p.interactions[0].point_world_m - Eigen::Vector3d(0, 0, 5)).norm(), 0.0, 1e-9);
    EXPECT_NEAR(p.delay_s * kSpeedOfLight_mps, sp + s, 1e-9);
    // Vertical polarisation along a vertical edge: the soft coefficient.
    cd soft, hard;
    kellerWedge(1.5, degToRad(phi), degToRad(phi_p), 1.0, &soft, &hard);
    const cd expected = kLambda / (4.0 * kPi) * soft / std::sqrt(sp * s * (sp + s)) *
                        std::polar(1.0, -kK * (sp + s));
    EXPECT_NEAR(std::abs(p.gain / expected - 1.0), 0.0, 2e-3) << phi;
  }
  // Inside the wedge (behind face 0 or face n) there is no diffracted path.
  Path p;
  EXPECT_FALSE(diffractor.diffract(scene, *corner, Eigen::Vector3d(5, 5, 5), 0.0, &p));
}

TEST(EdgeDiffraction, PerfectlyConductingWedgeIsReciprocal) {
  // Swapping the BS and the array (vertical polarisation at both) leaves delay and gain
  // unchanged and swaps the directions, for a vertical and for a roof edge (oblique, beta0 <
  // 90 deg, both polarisation parts).
  Scene scene;
  scene.addBuilding(box("block", 0, 0, 10, 10, 12, MaterialId::kMetal));
  const Eigen::Vector3d a(-20.0, 14.0, 3.0), b(15.0, -25.0, 16.0);
  DiffractionSettings settings;
  settings.wavelength_m = kLambda;
  settings.bs_pattern = ElementPattern::kIsotropic;
  settings.ego_pattern = ElementPattern::kIsotropic;
  auto pec = [](const Face&, double) { return FresnelCoefficients{}; };
  EdgeDiffractor from_a(scene, bsAt(a), settings, pec), from_b(scene, bsAt(b), settings, pec);
  int compared = 0;
  for (std::size_t e = 0; e < from_a.edges().size(); ++e) {
    Path ab, ba;
    const bool ok_ab = from_a.diffract(scene, from_a.edges()[e], b, 0.0, &ab);
    const bool ok_ba = from_b.diffract(scene, from_b.edges()[e], a, 0.0, &ba);
    ASSERT_EQ(ok_ab, ok_ba) << "edge " << e;
    if (!ok_ab) continue;
    ++compared;
    EXPECT_NEAR(ab.delay_s, ba.delay_s, 1e-18);
    EXPECT_NEAR(std::abs(ab.gain / ba.gain - 1.0), 0.0, 1e-9) << "edge " << e;
    EXPECT_NEAR(ab.aod_az_rad, ba.aoa_az_rad, 1e-12);
    EXPECT_NEAR(ab.aod_el_rad, ba.aoa_el_rad, 1e-12);
  }
  EXPECT_GE(compared, 2);
}

TEST(EdgeDiffraction, TotalFieldIsContinuousAcrossTheShadowBoundary) {
  Scene scene;
  scene.addBuilding(box("block", 0, 0, 10, 10, 100, MaterialId::kMetal));
  const double phi_p = 60.0;  // the shadow boundary at phi = 180 + 60 deg
  const Eigen::Vector3d tx = around(phi_p, 30.0, 5.0);
  ImageMethodTracerOptions o;
  o.max_order = 0;
  o.bs_pattern = ElementPattern::kIsotropic;
  o.ego_pattern = ElementPattern::kIsotropic;
  o.diffraction = true;
  auto totalAt = [&](double phi_deg, bool* los) {
    const Eigen::Vector3d rx = around(phi_deg, 20.0, 5.0);
    radio::EgoArrayLayout layout;
    for (radio::RoofArray& a : layout.arrays) a.offset_vehicle_m.setZero();
    layout.height_m = 5.0;
    ImageMethodTracer tracer(scene, bsAt(tx), layout, o);
    TrafficSnapshot snap;
    snap.ego.center_world_m = rx.head<2>();
    PathSet out;
    tracer.paths(snap, &out);
    cd total = 0.0;
    *los = false;
    for (const Path& p : out[0]) {
      if (p.order == 0) {
        *los = true;
        total += p.gain;
      } else if (p.interactions[0].point_world_m.head<2>().norm() < 1e-9) {
        total += p.gain;  // the corner's diffraction
      }
    }
    return total;
  };
  // Just across the boundary: the same total field on both sides.
  bool los_lit = false, los_shadow = true;
  const cd lit = totalAt(240.0 - 1e-3, &los_lit), shadow = totalAt(240.0 + 1e-3, &los_shadow);
  EXPECT_TRUE(los_lit);
  EXPECT_FALSE(los_shadow);
  EXPECT_LT(std::abs(20.0 * std::log10(std::abs(lit) / std::abs(shadow))), 0.1);
  // Through the transition region (about 1 deg wide here): the Fresnel knife-edge field
  // |E / E_0| = |(1 + j) / 2 int_nu^inf exp(-j pi t^2 / 2) dt|, nu = delta sqrt(2 s s' /
  // (lambda (s + s'))) (positive in the shadow), which the UTD reproduces near the boundary.
  for (double delta_deg : {-0.5, -0.2, -0.05, 0.0, 0.05, 0.2, 0.5}) {
    bool los = false;
    const double phi = 240.0 + delta_deg + (delta_deg == 0.0 ? 1e-3 : 0.0);
    const cd total = totalAt(phi, &los);
    const double free_space = kLambda / (4.0 * kPi * (tx - around(phi, 20.0, 5.0)).norm());
    const double nu = degToRad(delta_deg) * std::sqrt(2.0 * 30.0 * 20.0 / (kLambda * 50.0));
    double c = 0.0, s = 0.0;
    fresnelIntegrals(nu, &c, &s);
    const double knife = std::abs(cd(0.5, 0.5) * cd(0.5 - c, -(0.5 - s)));
    EXPECT_NEAR(20.0 * std::log10(std::abs(total) / free_space), 20.0 * std::log10(knife), 0.5)
        << "delta " << delta_deg << " deg";
  }
}

}  // namespace
}  // namespace canyon::channel
