#include "channel/raytrace/EdgeDiffraction.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Geometry>

#include "channel/radio/Constants.h"
#include "channel/raytrace/RayDirection.h"

namespace canyon::channel {
namespace {

using cd = std::complex<double>;

// Angle in [0, 2 pi).
double wrapPositive(double a) {
  a = std::fmod(a, 2.0 * kPi);
  return a < 0.0 ? a + 2.0 * kPi : a;
}

// cot((pi + sign beta) / (2n)) F(k L a_sign(beta)), the bracket of one UTD term.
cd utdTerm(double n, double sign, double beta, double kl) {
  const double big_n = std::round((beta + sign * kPi) / (2.0 * kPi * n));
  const double gamma = 2.0 * n * kPi * big_n - beta;  // = sign pi - eps at the boundary
  const double eps = sign * kPi - gamma;              // distance from the shadow boundary
  if (std::abs(eps) < 1e-12) return cd(0.0, 0.0);     // on the boundary: the two sides' mean
  const double c = std::cos(0.5 * gamma);
  const double a = 2.0 * c * c;
  const double arg = (kPi + sign * beta) / (2.0 * n);
  return std::cos(arg) / std::sin(arg) * utdTransition(kl * a);
}

}  // namespace

void fresnelIntegrals(double x, double* c, double* s) {
  const double ax = std::abs(x);
  double cv = 0.0, sv = 0.0;
  if (ax < 1.5) {
    // C = sum over even k, S over odd k of (-1)^floor(k/2) x (pi x^2 / 2)^k / (k! (2k + 1)).
    const double q = 0.5 * kPi * ax * ax;
    double term = ax;  // x q^k / k!
    for (int k = 0; k < 60; ++k) {
      if (k > 0) term *= q / k;
      const double sign = (k / 2) % 2 == 0 ? 1.0 : -1.0;
      if (k % 2 == 0) {
        cv += sign * term / (2 * k + 1);
      } else {
        sv += sign * term / (2 * k + 1);
      }
      if (term < 1e-17 * std::max(cv, 1e-300)) break;
    }
  } else {
    // Continued fraction (modified Lentz) of the complementary error function:
    // C + j S = (1 + j)/2 [1 - exp(j pi x^2 / 2) h], h the fraction below times (x - j x).
    const double pix2 = kPi * ax * ax;
    cd b(1.0, -pix2);
    cd cc = 1e300;
    cd d = 1.0 / b;
    cd h = d;
    double odd = -1.0;
    for (int k = 2; k < 200; ++k) {
      odd += 2.0;
      const double a = -odd * (odd + 1.0);
      b += 4.0;
      d = 1.0 / (a * d + b);
      cc = b + a / cc;
      const cd del = cc * d;
      h *= del;
      if (std::abs(del.real() - 1.0) + std::abs(del.imag()) < 1e-16) break;
    }
    h *= cd(ax, -ax);
    const cd cs = cd(0.5, 0.5) * (1.0 - std::polar(1.0, 0.5 * pix2) * h);
    cv = cs.real();
    sv = cs.imag();
  }
  if (x < 0.0) {
    cv = -cv;
    sv = -sv;
  }
  *c = cv;
  *s = sv;
}

std::complex<double> utdTransition(double x) {
  if (x <= 0.0) return cd(0.0, 0.0);
  if (x > 1e4) return cd(1.0 - 0.75 / (x * x), 0.5 / x);  // asymptotic, error O(x^-3)
  // int_v^inf exp(-j t^2) dt = sqrt(pi/2) [(1/2 - C(w)) - j (1/2 - S(w))], w = v sqrt(2/pi).
  double c = 0.0, s = 0.0;
  const double v = std::sqrt(x);
  fresnelIntegrals(v * std::sqrt(2.0 / kPi), &c, &s);
  const cd tail = std::sqrt(0.5 * kPi) * cd(0.5 - c, -(0.5 - s));
  return cd(0.0, 2.0) * v * std::polar(1.0, x) * tail;
}

UtdCoefficients utdWedgeCoefficients(const WedgeDiffraction& w) {
  const double kl = w.wavenumber_rpm * w.distance_param_m;
  const double minus = w.phi_rad - w.phi_p_rad, plus = w.phi_rad + w.phi_p_rad;
  const cd scale = -std::polar(1.0, -0.25 * kPi) /
                   (2.0 * w.n * std::sqrt(2.0 * kPi * w.wavenumber_rpm) * w.sin_beta0);
  const cd d1 = scale * utdTerm(w.n, +1.0, minus, kl);  // incident shadow boundary
  const cd d2 = scale * utdTerm(w.n, -1.0, minus, kl);
  const cd d3 = scale * utdTerm(w.n, +1.0, plus, kl);  // reflection boundary of face n
  const cd d4 = scale * utdTerm(w.n, -1.0, plus, kl);  // reflection boundary of face 0
  UtdCoefficients out;
  out.soft = d1 + d2 + w.facen.te * d3 + w.face0.te * d4;
  out.hard = d1 + d2 + w.facen.tm * d3 + w.face0.tm * d4;
  return out;
}

double kellerPointParameter(const Eigen::Vector3d& s, const Eigen::Vector3d& r,
                            const Eigen::Vector3d& a, const Eigen::Vector3d& e) {
  // Along the edge: t_s, t_r; distances to the line: d_s, d_r. Equal angles with the edge,
  // (t - t_s) / d_s = (t_r - t) / d_r, give t.
  const double ts = (s - a).dot(e), tr = (r - a).dot(e);
  const double ds = ((s - a) - ts * e).norm(), dr = ((r - a) - tr * e).norm();
  if (ds + dr <= 0.0) return 0.5 * (ts + tr);
  return (ts * dr + tr * ds) / (ds + dr);
}

EdgeDiffractor::EdgeDiffractor(const Scene& scene, const radio::BsArray& bs,
                               DiffractionSettings settings, FresnelOfFace fresnel)
    : bs_(bs), settings_(std::move(settings)), fresnel_(std::move(fresnel)) {
  if (settings_.building_edges) {
    const std::vector<Face>& faces = scene.faces();
    for (int b = 0; b < static_cast<int>(scene.buildings().size()); ++b) {
      chain_.clear();
      int roof = -1;
      for (int f = 0; f < scene.numStaticFaces(); ++f) {
        const Face& face = faces[static_cast<std::size_t>(f)];
        if (face.kind != SurfaceKind::kBuilding || face.owner != b) continue;
        if (face.roof_of_building >= 0) {
          roof = f;
        } else {
          chain_.push_back(f);
        }
      }
      std::sort(chain_.begin(), chain_.end(), [&](int x, int y) {
        return faces[static_cast<std::size_t>(x)].local_index <
               faces[static_cast<std::size_t>(y)].local_index;
      });
      addChain(scene, chain_, roof);
    }
  }
  num_static_edges_ = static_cast<int>(edges_.size());
}

void EdgeDiffractor::addChain(const Scene& scene, const std::vector<int>& walls, int roof) {
  const std::vector<Face>& faces = scene.faces();
  const std::size_t n = walls.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Face& f = faces[static_cast<std::size_t>(walls[i])];
    const Face& g = faces[static_cast<std::size_t>(walls[(i + 1) % n])];
    // The top edge of wall f, shared with the roof: a right-angle wedge.
    if (roof >= 0) {
      Edge top;
      top.start_m = f.origin_world_m + f.length_v_m * f.axis_v_world;
      top.dir = f.axis_u_world;
      top.length_m = f.length_u_m;
      top.t0 = -f.axis_v_world;
      top.n0 = f.normal_world;
      top.n = 1.5;
      top.face0 = walls[i];
      top.facen = roof;
      edges_.push_back(top);
    }
    // The vertical edge where f ends and g begins, if the corner is convex.
    if (f.axis_u_world.cross(g.axis_u_world).z() <= 1e-12) continue;
    Edge v;
    v.start_m = f.origin_world_m + f.length_u_m * f.axis_u_world;
    v.dir = Eigen::Vector3d::UnitZ();
    v.length_m = std::min(f.length_v_m, g.length_v_m);
    v.t0 = -f.axis_u_world;
    v.n0 = f.normal_world;
    const Eigen::Vector3d& tn = g.axis_u_world;
    v.n = wrapPositive(std::atan2(tn.dot(v.n0), tn.dot(v.t0))) / kPi;
    v.face0 = walls[i];
    v.facen = walls[(i + 1) % n];
    edges_.push_back(v);
  }
}

void EdgeDiffractor::beginStep(const Scene& scene) {
  edges_.resize(static_cast<std::size_t>(num_static_edges_));
  if (!settings_.vehicle_edges) return;
  const int first = scene.numStaticFaces();
  const int count = static_cast<int>(scene.faces().size()) - first;
  for (int v = 0; v + kFacesPerVehicle <= count; v += kFacesPerVehicle) {
    const int base = first + v;
    // Around the box counter-clockwise: front, left, back, right (Scene::setVehicles).
    chain_.assign(
        {base + kVehicleFront, base + kVehicleLeft, base + kVehicleBack, base + kVehicleRight});
    addChain(scene, chain_, base + kVehicleRoof);
  }
}

bool EdgeDiffractor::diffract(const Scene& scene, const Edge& edge, const Eigen::Vector3d& rx,
                              double rx_boresight_az_rad, Path* path) const {
  constexpr double kEndMarginM = 1e-6, kAngleMargin = 1e-9;
  const Eigen::Vector3d& tx = bs_.position_world_m;
  const double t = kellerPointParameter(tx, rx, edge.start_m, edge.dir);
  if (!(t > kEndMarginM && t < edge.length_m - kEndMarginM)) return false;
  const Eigen::Vector3d q = edge.start_m + t * edge.dir;
  const Eigen::Vector3d to_q = q - tx, to_rx = rx - q;
  const double sp = to_q.norm(), s = to_rx.norm();
  if (sp < 1e-3 || s < 1e-3) return false;
  // Angles from face 0 through the exterior, in the plane normal to the edge.
  auto angleOf = [&](const Eigen::Vector3d& v) {
    const Eigen::Vector3d w = v - v.dot(edge.dir) * edge.dir;
    return wrapPositive(std::atan2(w.dot(edge.n0), w.dot(edge.t0)));
  };
  const double wedge = edge.n * kPi;
  WedgeDiffraction w;
  w.n = edge.n;
  w.phi_p_rad = angleOf(tx - q);
  w.phi_rad = angleOf(rx - q);
  if (!(w.phi_p_rad > kAngleMargin && w.phi_p_rad < wedge - kAngleMargin &&
        w.phi_rad > kAngleMargin && w.phi_rad < wedge - kAngleMargin))
    return false;
  const Eigen::Vector3d k_in = to_q / sp, k_out = to_rx / s;
  w.sin_beta0 = std::max(k_in.cross(edge.dir).norm(), 1e-9);
  w.distance_param_m = s * sp * w.sin_beta0 * w.sin_beta0 / (s + sp);
  w.wavenumber_rpm = 2.0 * kPi / settings_.wavelength_m;
  const std::vector<Face>& faces = scene.faces();
  const Face& f0 = faces[static_cast<std::size_t>(edge.face0)];
  const Face& fn = faces[static_cast<std::size_t>(edge.facen)];
  w.face0 = fresnel_(f0, std::min(1.0, std::abs(std::sin(w.phi_p_rad))));
  w.facen = fresnel_(fn, std::min(1.0, std::abs(std::sin(wedge - w.phi_rad))));
  const UtdCoefficients d = utdWedgeCoefficients(w);

  // Ray-fixed bases: b in the plane of the ray and the edge, p = k x b.
  auto edgePlane = [&](const Eigen::Vector3d& k) {
    Eigen::Vector3d b = edge.dir - edge.dir.dot(k) * k;
    return Eigen::Vector3d(b / std::max(b.norm(), 1e-12));
  };
  const Eigen::Vector3d b_in = edgePlane(k_in), p_in = k_in.cross(b_in);
  const Eigen::Vector3d b_out = edgePlane(k_out), p_out = k_out.cross(b_out);
  const Eigen::Vector3d e_i = verticalPolarisation(k_in);
  const Eigen::Vector3d e_rx = verticalPolarisation(k_out);
  const cd polarisation =
      d.soft * e_i.dot(b_in) * b_out.dot(e_rx) + d.hard * e_i.dot(p_in) * p_out.dot(e_rx);

  const Eigen::Vector3d aoa_dir = -k_out;
  path->aod_az_rad = azimuthOf(k_in);
  path->aod_el_rad = elevationOf(k_in);
  path->aoa_az_rad = azimuthOf(aoa_dir);
  path->aoa_el_rad = elevationOf(aoa_dir);
  const double g_bs = elementPowerGain(settings_.bs_pattern, path->aod_az_rad, path->aod_el_rad,
                                       bs_.boresight_az_world_rad);
  const double g_rx = elementPowerGain(settings_.ego_pattern, path->aoa_az_rad, path->aoa_el_rad,
                                       rx_boresight_az_rad);
  const double length = sp + s;
  const double phase = -2.0 * kPi * std::fmod(length / settings_.wavelength_m, 1.0);
  path->gain = settings_.wavelength_m / (4.0 * kPi) * polarisation *
               std::sqrt(g_bs * g_rx / (sp * s * length)) * std::polar(1.0, phase);
  path->delay_s = length / kSpeedOfLight_mps;
  path->order = 1;
  for (Interaction& in : path->interactions) in = Interaction{};
  Interaction& in = path->interactions[0];
  in.point_world_m = q;
  in.kind = f0.kind;
  in.mechanism = InteractionKind::kDiffraction;
  in.surface_id = edge.face0;
  return true;
}

void EdgeDiffractor::addPaths(const Scene& scene, int array, const Eigen::Vector3d& rx,
                              double rx_boresight_az_rad, std::vector<Path>* out) {
  std::vector<Path>& found = found_[static_cast<std::size_t>(array)];
  found.clear();
  const Eigen::Vector3d& tx = bs_.position_world_m;
  Path p;
  for (const Edge& edge : edges_) {
    if (!diffract(scene, edge, rx, rx_boresight_az_rad, &p)) continue;
    if (std::norm(p.gain) < settings_.min_power_linear) continue;
    const Eigen::Vector3d& q = p.interactions[0].point_world_m;
    if (scene.segmentBlocked(tx, q, edge.face0, edge.facen) ||
        scene.segmentBlocked(q, rx, edge.face0, edge.facen))
      continue;
    found.push_back(p);
  }
  std::sort(found.begin(), found.end(), [](const Path& a, const Path& b) {
    const double pa = std::norm(a.gain), pb = std::norm(b.gain);
    return pa != pb ? pa > pb : a.delay_s < b.delay_s;
  });
  const std::size_t keep = std::min(found.size(), static_cast<std::size_t>(settings_.max_paths));
  out->insert(out->end(), found.begin(), found.begin() + static_cast<std::ptrdiff_t>(keep));
}

}  // namespace canyon::channel
