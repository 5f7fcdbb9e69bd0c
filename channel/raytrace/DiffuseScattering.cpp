#include "channel/raytrace/DiffuseScattering.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>
#include <utility>

#include <Eigen/Geometry>

#include "channel/radio/Constants.h"
#include "channel/raytrace/RayDirection.h"

namespace canyon::channel {
namespace {

constexpr double kFrontEpsM = 1e-9;
constexpr double kLn10 = 2.302585092994045684;
constexpr int kPatchTiles = 4;        // patches of up to 4 x 4 tiles
constexpr int kPatchesPerBlock = 16;  // blocks of up to 16 patches

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::uint64_t combine(std::uint64_t h, std::uint64_t v) {
  return splitmix64(h ^ (v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2)));
}

// FNV-1a: a stable hash of a vehicle id (std::hash is not specified across libraries).
std::uint64_t hashString(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

double patternPeak(ElementPattern p) {
  return p == ElementPattern::kIsotropic ? 1.0 : std::pow(10.0, 0.1 * k3gppMaxGainDbi);
}

double sideOf(const Face& f, const Eigen::Vector3d& p) {
  return f.normal_world.dot(p) - f.plane_offset_m;
}

}  // namespace

ScatteringParameters faceScattering(const Scene& scene, const Face& face,
                                    const DiffuseSettings& settings) {
  switch (face.kind) {
    case SurfaceKind::kGround:
      return settings.ground;
    case SurfaceKind::kVehicle:
      return settings.vehicle;
    case SurfaceKind::kBuilding: {
      const Building& b = scene.buildings()[static_cast<std::size_t>(face.owner)];
      if (b.scattering) return *b.scattering;
      if (b.material == MaterialId::kConcrete || b.material == MaterialId::kBrick)
        return settings.concrete;
      if (b.material == MaterialId::kGlass) return settings.glass;
      return defaultScattering(b.material);
    }
    case SurfaceKind::kOther:
      break;
  }
  return defaultScattering(face.material);
}

DiffuseScatterer::DiffuseScatterer(const Scene& scene, const radio::BsArray& bs,
                                   DiffuseSettings settings, const FresnelOfFace& fresnel)
    : bs_(bs), settings_(std::move(settings)) {
  bs_gain_max_ = patternPeak(settings_.bs_pattern);
  rx_gain_max_ = patternPeak(settings_.ego_pattern);
  const Eigen::Vector3d& tx = bs_.position_world_m;
  const std::vector<Face>& faces = scene.faces();
  const int num_static = scene.numStaticFaces();
  // Static reflectors of the two-hop paths: the BS strictly in front.
  std::vector<int> mirrors;
  std::vector<Eigen::Vector3d> images;
  if (settings_.two_hop) {
    for (int f = 0; f < num_static; ++f) {
      const Face& face = faces[static_cast<std::size_t>(f)];
      const bool on =
          face.kind == SurfaceKind::kGround ? settings_.tile_ground : settings_.tile_buildings;
      const double side = sideOf(face, tx);
      if (!on || side <= kFrontEpsM) continue;
      mirrors.push_back(f);
      images.push_back(tx - 2.0 * side * face.normal_world);
    }
  }
  for (int g = 0; g < num_static; ++g) {
    const Face& face = faces[static_cast<std::size_t>(g)];
    const bool on =
        face.kind == SurfaceKind::kGround ? settings_.tile_ground : settings_.tile_buildings;
    if (!on) continue;
    if (faceScattering(scene, face, settings_).s <= 0.0) continue;
    tileFace(scene, g, &tile_centres_, &tile_areas_, &tile_ids_);
    num_static_tiles_ += static_cast<int>(tile_centres_.size());
    // Direct illumination, then one run per mirror, so that each run is one face and source.
    const int direct_begin = static_cast<int>(static_.size());
    for (std::size_t t = 0; t < tile_centres_.size(); ++t) {
      const Eigen::Vector3d& c = tile_centres_[t];
      if (sideOf(face, tx) <= kFrontEpsM) break;
      if (scene.segmentBlocked(tx, c, -1, g)) continue;
      Illumination ill;
      if (illuminate(scene, g, c, tile_areas_[t], tile_ids_[t], tx, 1.0, -1, tx, &ill))
        static_.push_back(ill);
    }
    appendPatches(static_, direct_begin, static_cast<int>(static_.size()), &static_patches_,
                  &static_blocks_);
    for (std::size_t m = 0; m < mirrors.size(); ++m) {
      const int f = mirrors[m];
      if (f == g) continue;
      const Face& mirror = faces[static_cast<std::size_t>(f)];
      const Eigen::Vector3d& image = images[m];
      const ScatteringParameters mirror_er = faceScattering(scene, mirror, settings_);
      const int begin = static_cast<int>(static_.size());
      for (std::size_t t = 0; t < tile_centres_.size(); ++t) {
        const Eigen::Vector3d& c = tile_centres_[t];
        if (sideOf(mirror, c) <= kFrontEpsM) continue;
        const Eigen::Vector3d d = c - image;
        const double den = mirror.normal_world.dot(d);
        if (den <= 0.0) continue;
        const double s = (mirror.plane_offset_m - mirror.normal_world.dot(image)) / den;
        if (!(s > 0.0 && s < 1.0)) continue;
        const Eigen::Vector3d p = image + s * d;
        if (sideOf(face, p) <= kFrontEpsM) continue;
        if (!scene.faceContains(f, p, 1e-9)) continue;
        if (scene.segmentBlocked(tx, p, -1, f) || scene.segmentBlocked(p, c, f, g)) continue;
        // Power reflected by the bounce for the BS's vertical polarisation: its TE part
        // |Gamma_TE|^2 and its TM part |Gamma_TM|^2, and the roughness loss (1 - S^2).
        const Eigen::Vector3d k = (p - tx).normalized();
        const double cos_inc = std::clamp(-k.dot(mirror.normal_world), 0.0, 1.0);
        const FresnelCoefficients gamma = fresnel(mirror, cos_inc);
        Eigen::Vector3d e = Eigen::Vector3d::UnitZ() - k.z() * k;
        e = e.norm() > 1e-9 ? e.normalized() : Eigen::Vector3d(1, 0, 0);
        Eigen::Vector3d sv = k.cross(mirror.normal_world);
        const double e_s2 = sv.norm() > 1e-12 ? std::pow(e.dot(sv.normalized()), 2) : 0.5;
        const double reflected = std::norm(gamma.te) * e_s2 + std::norm(gamma.tm) * (1.0 - e_s2);
        const double r = std::sqrt(reflected) * erSpecularFactor(mirror_er);
        Illumination ill;
        if (illuminate(scene, g, c, tile_areas_[t], combine(tile_ids_[t], 1000003ull + f), image, r,
                       f, p, &ill))
          static_.push_back(ill);
      }
      appendPatches(static_, begin, static_cast<int>(static_.size()), &static_patches_,
                    &static_blocks_);
    }
  }
}

void DiffuseScatterer::tileFace(const Scene& scene, int face_index,
                                std::vector<Eigen::Vector3d>* centres, std::vector<double>* areas,
                                std::vector<std::uint64_t>* ids) const {
  centres->clear();
  areas->clear();
  ids->clear();
  const Face& face = scene.faces()[static_cast<std::size_t>(face_index)];
  Eigen::Vector3d origin = face.origin_world_m;
  double lu = face.length_u_m, lv = face.length_v_m;
  std::uint64_t base = 0;
  if (face.kind == SurfaceKind::kVehicle) {
    base = combine(hashString(scene.vehicleId(face.owner)), 7919ull + face.local_index);
  } else {
    base = combine(0x7a11e5ull, static_cast<std::uint64_t>(face_index));
  }
  if (face.unbounded) {
    // The ground: the buildings' bounding box plus a margin (or a square around the BS).
    Eigen::Vector2d lo(bs_.position_world_m.x(), bs_.position_world_m.y()), hi = lo;
    if (scene.buildings().empty()) {
      lo -= Eigen::Vector2d::Constant(50.0);
      hi += Eigen::Vector2d::Constant(50.0);
    }
    for (const Building& b : scene.buildings())
      for (const Eigen::Vector2d& p : b.footprint_world_m) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    lo -= Eigen::Vector2d::Constant(settings_.ground_margin_m);
    hi += Eigen::Vector2d::Constant(settings_.ground_margin_m);
    origin = Eigen::Vector3d(lo.x(), lo.y(), 0.0);
    lu = hi.x() - lo.x();
    lv = hi.y() - lo.y();
  }
  const int nu = std::max(1, static_cast<int>(std::ceil(lu / settings_.tile_size_m - 1e-9)));
  const int nv = std::max(1, static_cast<int>(std::ceil(lv / settings_.tile_size_m - 1e-9)));
  const double du = lu / nu, dv = lv / nv;
  const Eigen::Vector3d u = face.unbounded ? Eigen::Vector3d::UnitX() : face.axis_u_world;
  const Eigen::Vector3d v = face.unbounded ? Eigen::Vector3d::UnitY() : face.axis_v_world;
  // Roofs of the buildings, to drop ground tiles under a building.
  std::vector<int> roofs;
  if (face.unbounded)
    for (int f = 0; f < scene.numStaticFaces(); ++f)
      if (scene.faces()[static_cast<std::size_t>(f)].roof_of_building >= 0) roofs.push_back(f);
  // Block order (kPatchTiles x kPatchTiles), so that consecutive tiles are neighbours.
  for (int bj = 0; bj < nv; bj += kPatchTiles)
    for (int bi = 0; bi < nu; bi += kPatchTiles)
      for (int j = bj; j < std::min(nv, bj + kPatchTiles); ++j)
        for (int i = bi; i < std::min(nu, bi + kPatchTiles); ++i) {
          const Eigen::Vector3d c = origin + (i + 0.5) * du * u + (j + 0.5) * dv * v;
          if (face.roof_of_building >= 0 && !scene.faceContains(face_index, c, 0.0)) continue;
          bool under = false;
          for (int r : roofs) {
            const Eigen::Vector3d up(c.x(), c.y(),
                                     scene.faces()[static_cast<std::size_t>(r)].origin_world_m.z());
            if (scene.faceContains(r, up, 0.0)) {
              under = true;
              break;
            }
          }
          if (under) continue;
          centres->push_back(c);
          areas->push_back(du * dv);
          ids->push_back(combine(
              base, static_cast<std::uint64_t>(j) * 1000003ull + static_cast<std::uint64_t>(i)));
        }
}

bool DiffuseScatterer::illuminate(const Scene& scene, int face_index, const Eigen::Vector3d& c,
                                  double area, std::uint64_t tile_id, const Eigen::Vector3d& source,
                                  double source_amplitude, int bounce_face,
                                  const Eigen::Vector3d& bounce, Illumination* out) const {
  const Face& face = scene.faces()[static_cast<std::size_t>(face_index)];
  const ScatteringParameters er = faceScattering(scene, face, settings_);
  const Eigen::Vector3d d = c - source;
  const double r_i = d.norm();
  if (r_i < 1e-6 || er.s <= 0.0) return false;
  const Eigen::Vector3d k_in = d / r_i;
  const double cos_i = -k_in.dot(face.normal_world);
  if (cos_i <= 0.0) return false;
  const Eigen::Vector3d first = bounce_face >= 0 ? bounce : c;
  const Eigen::Vector3d leave = (first - bs_.position_world_m).normalized();
  const double g_bs = elementPowerGain(settings_.bs_pattern, azimuthOf(leave), elevationOf(leave),
                                       bs_.boresight_az_world_rad);
  // Degli-Esposti et al. 2007 eq. 3-4: E_s0^2 = (K S / (r_i r_s))^2 dA cos(theta_i) / F, F the
  // lobe's integral over the half-space (here with the backscatter share).
  double lobe_norm = er.lambda * erLobeIntegral(er.alpha_r, cos_i);
  if (er.lambda < 1.0) lobe_norm += (1.0 - er.lambda) * erLobeIntegral(er.alpha_i, cos_i);
  out->centre_m = c;
  out->normal = face.normal_world;
  out->specular_dir = k_in - 2.0 * k_in.dot(face.normal_world) * face.normal_world;
  out->back_dir = -k_in;
  out->first_point_m = first;
  out->bounce_m = bounce;
  out->amplitude = settings_.wavelength_m / (4.0 * kPi) *
                   std::sqrt(area * er.s * er.s * cos_i / lobe_norm * g_bs) * source_amplitude /
                   r_i;
  out->incident_length_m = r_i;
  out->phase_rad =
      2.0 * kPi * static_cast<double>(combine(settings_.seed, tile_id) >> 11) * 0x1.0p-53;
  out->lambda = er.lambda;
  out->alpha_r = er.alpha_r;
  out->alpha_i = er.alpha_i;
  out->face = face_index;
  out->bounce_face = bounce_face;
  return true;
}

void DiffuseScatterer::appendPatches(const std::vector<Illumination>& ills, int begin, int end,
                                     std::vector<Patch>* patches,
                                     std::vector<Patch>* blocks) const {
  constexpr int kPerPatch = kPatchTiles * kPatchTiles;
  const int first_patch = static_cast<int>(patches->size());
  for (int b = begin; b < end; b += kPerPatch) {
    const int e = std::min(end, b + kPerPatch);
    Eigen::Vector3d lo = ills[static_cast<std::size_t>(b)].centre_m, hi = lo;
    Patch p;
    p.min_incident_m = std::numeric_limits<double>::infinity();
    for (int i = b; i < e; ++i) {
      const Illumination& ill = ills[static_cast<std::size_t>(i)];
      lo = lo.cwiseMin(ill.centre_m);
      hi = hi.cwiseMax(ill.centre_m);
      p.max_amplitude = std::max(p.max_amplitude, ill.amplitude);
      p.min_incident_m = std::min(p.min_incident_m, ill.incident_length_m);
    }
    p.centre_m = 0.5 * (lo + hi);
    p.radius_m = 0.5 * (hi - lo).norm() + 1e-9;
    const Illumination& first = ills[static_cast<std::size_t>(b)];
    p.normal = first.normal;
    p.offset = first.normal.dot(first.centre_m);
    p.specular_dir = first.specular_dir;
    p.back_dir = first.back_dir;
    p.lambda = first.lambda;
    p.alpha_r = first.alpha_r;
    p.alpha_i = first.alpha_i;
    p.begin = b;
    p.end = e;
    patches->push_back(p);
  }
  const int last_patch = static_cast<int>(patches->size());
  for (int b = first_patch; b < last_patch; b += kPatchesPerBlock) {
    const int e = std::min(last_patch, b + kPatchesPerBlock);
    Patch block = (*patches)[static_cast<std::size_t>(b)];
    Eigen::Vector3d lo = block.centre_m, hi = lo;
    for (int i = b; i < e; ++i) {
      const Patch& p = (*patches)[static_cast<std::size_t>(i)];
      lo = lo.cwiseMin(p.centre_m);
      hi = hi.cwiseMax(p.centre_m);
      block.max_amplitude = std::max(block.max_amplitude, p.max_amplitude);
      block.min_incident_m = std::min(block.min_incident_m, p.min_incident_m);
    }
    block.centre_m = 0.5 * (lo + hi);
    block.radius_m = 0.0;
    for (int i = b; i < e; ++i) {
      const Patch& p = (*patches)[static_cast<std::size_t>(i)];
      block.radius_m = std::max(block.radius_m, (p.centre_m - block.centre_m).norm() + p.radius_m);
    }
    block.begin = b;
    block.end = e;
    blocks->push_back(block);
  }
}

void DiffuseScatterer::beginStep(const Scene& scene) {
  dynamic_.clear();
  dynamic_patches_.clear();
  dynamic_blocks_.clear();
  if (!settings_.tile_vehicles || settings_.vehicle.s <= 0.0) return;
  const Eigen::Vector3d& tx = bs_.position_world_m;
  const std::vector<Face>& faces = scene.faces();
  for (int f = scene.numStaticFaces(); f < static_cast<int>(faces.size()); ++f) {
    if (sideOf(faces[static_cast<std::size_t>(f)], tx) <= kFrontEpsM) continue;
    tileFace(scene, f, &tile_centres_, &tile_areas_, &tile_ids_);
    const int begin = static_cast<int>(dynamic_.size());
    for (std::size_t t = 0; t < tile_centres_.size(); ++t) {
      Illumination ill;
      if (illuminate(scene, f, tile_centres_[t], tile_areas_[t], tile_ids_[t], tx, 1.0, -1, tx,
                     &ill))
        dynamic_.push_back(ill);
    }
    appendPatches(dynamic_, begin, static_cast<int>(dynamic_.size()), &dynamic_patches_,
                  &dynamic_blocks_);
  }
}

double DiffuseScatterer::patchBound(const Patch& p, const Eigen::Vector3d& rx,
                                    double rx_boresight_az_rad, double cut) const {
  if (p.normal.dot(rx) - p.offset <= kFrontEpsM) return 0.0;  // the array behind the face
  const Eigen::Vector3d d = rx - p.centre_m;
  const double centre_dist = d.norm();
  if (centre_dist < 1e-9) return std::numeric_limits<double>::infinity();
  const double dist = std::max(centre_dist - p.radius_m, 1e-3);
  const double a = p.max_amplitude / dist;
  // Angular slack of the lobe: the array's direction varies across the patch by up to
  // radius / dist, the specular (and back) directions by up to ~2 radius / r_i.
  const double sin_eps = std::min(
      1.0, p.radius_m / dist + 2.5 * p.radius_m / std::max(p.min_incident_m - p.radius_m, 1e-3));
  const double cos_eps = std::sqrt(1.0 - sin_eps * sin_eps);
  const Eigen::Vector3d u = d / centre_dist;
  auto lobeBound = [&](const Eigen::Vector3d& axis, int alpha) {
    const double c = u.dot(axis);
    if (c >= cos_eps) return 1.0;
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    return erLobe(alpha, c * cos_eps + s * sin_eps);  // the lobe at psi - eps
  };
  double shape = p.lambda * lobeBound(p.specular_dir, p.alpha_r);
  if (p.lambda < 1.0) shape += (1.0 - p.lambda) * lobeBound(p.back_dir, p.alpha_i);
  // The element pattern decreases with |azimuth - boresight| and |elevation|: bound it by its
  // value at the patch's nearest angles (its angular radius off the centre's direction).
  const double bound = a * a * shape * rx_gain_max_;
  if (bound < cut || settings_.ego_pattern == ElementPattern::kIsotropic) return bound;
  const double eps = std::asin(std::min(1.0, p.radius_m / dist));
  // Direction from the array to the patch, off the boresight (atan2 of cross and dot).
  const double bx = std::cos(rx_boresight_az_rad), by = std::sin(rx_boresight_az_rad);
  const double az = std::atan2(bx * -u.y() - by * -u.x(), bx * -u.x() + by * -u.y());
  const double el = std::asin(std::clamp(-u.z(), -1.0, 1.0));
  const double az_near = std::max(0.0, std::abs(az) - eps);
  const double el_near = std::max(0.0, std::abs(el) - eps);
  const double gain_db = elementGainDbiOffBoresight(settings_.ego_pattern, az_near, el_near);
  return a * a * shape * std::exp(0.1 * kLn10 * gain_db);
}

namespace {
// Strongest first, ties by index: a total order, so the selection is deterministic.
bool ranksAbove(double power_a, int index_a, double power_b, int index_b) {
  return power_a != power_b ? power_a > power_b : index_a < index_b;
}
}  // namespace

bool DiffuseScatterer::blocked(const Scene& scene, const Illumination& ill, bool dynamic,
                               const Eigen::Vector3d& rx) const {
  // The array side against every blocker; the BS side against the vehicles (the static
  // blockage of static tiles was tested at construction), or everything for vehicle tiles.
  const Eigen::Vector3d& tx = bs_.position_world_m;
  if (scene.segmentBlocked(ill.centre_m, rx, ill.face, -1)) return true;
  if (dynamic) return scene.segmentBlocked(tx, ill.centre_m, -1, ill.face);
  if (ill.bounce_face >= 0)
    return scene.segmentBlockedByVehicles(tx, ill.bounce_m, -1, ill.bounce_face) ||
           scene.segmentBlockedByVehicles(ill.bounce_m, ill.centre_m, ill.bounce_face, ill.face);
  return scene.segmentBlockedByVehicles(tx, ill.centre_m, -1, ill.face);
}

void DiffuseScatterer::scanPatch(const Scene& scene, const Patch& patch, bool dynamic,
                                 const Eigen::Vector3d& rx, double rx_boresight_az_rad,
                                 ArrayScratch* scratch) const {
  const std::vector<Illumination>& ills = dynamic ? dynamic_ : static_;
  std::vector<Candidate>& accepted = scratch->accepted;
  const std::size_t k = static_cast<std::size_t>(settings_.max_paths);
  for (int i = patch.begin; i < patch.end; ++i) {
    const Illumination& ill = ills[static_cast<std::size_t>(i)];
    const int index = dynamic ? -1 - i : i;
    const bool full = accepted.size() >= k;
    const double cut = std::max(settings_.min_power_linear, full ? accepted.back().power : 0.0);
    const Eigen::Vector3d d = rx - ill.centre_m;
    const double r_s = d.norm();
    const double a = ill.amplitude / r_s;
    if (a * a * rx_gain_max_ < cut) continue;
    const Eigen::Vector3d u = d / r_s;
    double shape = ill.lambda * erLobe(ill.alpha_r, u.dot(ill.specular_dir));
    if (ill.lambda < 1.0) shape += (1.0 - ill.lambda) * erLobe(ill.alpha_i, u.dot(ill.back_dir));
    const double bound = a * a * shape * rx_gain_max_;
    if (bound < cut) continue;
    const Eigen::Vector3d back = -u;  // from the array toward the tile
    const double power = a * a * shape *
                         elementPowerGain(settings_.ego_pattern, azimuthOf(back), elevationOf(back),
                                          rx_boresight_az_rad);
    if (power < settings_.min_power_linear) continue;
    if (full && !ranksAbove(power, index, accepted.back().power, accepted.back().index)) continue;
    if (blocked(scene, ill, dynamic, rx)) continue;
    auto at = std::find_if(accepted.begin(), accepted.end(), [&](const Candidate& c) {
      return ranksAbove(power, index, c.power, c.index);
    });
    accepted.insert(at, Candidate{power, index});
    if (accepted.size() > k) accepted.pop_back();
  }
}

void DiffuseScatterer::addPaths(const Scene& scene, int array, const Eigen::Vector3d& rx,
                                double rx_boresight_az_rad, std::vector<Path>* out) {
  ArrayScratch& scratch = scratch_[static_cast<std::size_t>(array)];
  std::vector<HeapItem>& heap = scratch.heap;
  heap.clear();
  scratch.accepted.clear();
  const double floor = settings_.min_power_linear;
  const std::size_t k = static_cast<std::size_t>(settings_.max_paths);
  // Best first over blocks, then their patches, then the tiles: pop the largest bound; stop
  // once max_paths unblocked paths are at least as strong as it (exact: no skipped tile could
  // rank above them).
  auto below = [](const HeapItem& a, const HeapItem& b) {  // heap order: a below b
    return a.bound != b.bound ? a.bound < b.bound : a.key > b.key;
  };
  auto push = [&](const Patch& p, int index, bool dynamic, bool block) {
    const double cut =
        std::max(floor, scratch.accepted.size() >= k ? scratch.accepted.back().power : 0.0);
    const double bound = patchBound(p, rx, rx_boresight_az_rad, cut);
    if (!(bound > 0.0) || bound < cut) return;
    heap.push_back({bound, index * 4 + (dynamic ? 2 : 0) + (block ? 1 : 0)});
    std::push_heap(heap.begin(), heap.end(), below);
  };
  for (std::size_t i = 0; i < static_blocks_.size(); ++i)
    push(static_blocks_[i], static_cast<int>(i), false, true);
  for (std::size_t i = 0; i < dynamic_blocks_.size(); ++i)
    push(dynamic_blocks_[i], static_cast<int>(i), true, true);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), below);
    const HeapItem top = heap.back();
    heap.pop_back();
    if (scratch.accepted.size() >= k && top.bound < scratch.accepted.back().power) break;
    const int index = top.key / 4;
    const bool dynamic = (top.key & 2) != 0;
    const std::vector<Patch>& patches = dynamic ? dynamic_patches_ : static_patches_;
    if ((top.key & 1) != 0) {
      const Patch& block =
          (dynamic ? dynamic_blocks_ : static_blocks_)[static_cast<std::size_t>(index)];
      for (int p = block.begin; p < block.end; ++p)
        push(patches[static_cast<std::size_t>(p)], p, dynamic, false);
    } else {
      scanPatch(scene, patches[static_cast<std::size_t>(index)], dynamic, rx, rx_boresight_az_rad,
                &scratch);
    }
  }

  const Eigen::Vector3d& tx = bs_.position_world_m;
  const std::vector<Face>& faces = scene.faces();
  for (const Candidate& c : scratch.accepted) {
    const bool dynamic = c.index < 0;
    const Illumination& ill = dynamic ? dynamic_[static_cast<std::size_t>(-1 - c.index)]
                                      : static_[static_cast<std::size_t>(c.index)];
    const Eigen::Vector3d d = ill.centre_m - rx;
    const double r_s = d.norm();
    const Eigen::Vector3d aoa = d / r_s;
    const Eigen::Vector3d aod = (ill.first_point_m - tx).normalized();
    const double length = ill.incident_length_m + r_s;
    const double phase =
        -2.0 * kPi * std::fmod(length / settings_.wavelength_m, 1.0) + ill.phase_rad;
    Path p;
    p.gain = std::polar(std::sqrt(c.power), phase);
    p.delay_s = length / kSpeedOfLight_mps;
    p.aod_az_rad = azimuthOf(aod);
    p.aod_el_rad = elevationOf(aod);
    p.aoa_az_rad = azimuthOf(aoa);
    p.aoa_el_rad = elevationOf(aoa);
    int n = 0;
    if (ill.bounce_face >= 0) {
      Interaction& b = p.interactions[0];
      b.point_world_m = ill.bounce_m;
      b.kind = faces[static_cast<std::size_t>(ill.bounce_face)].kind;
      b.mechanism = InteractionKind::kReflection;
      b.surface_id = ill.bounce_face;
      n = 1;
    }
    Interaction& t = p.interactions[static_cast<std::size_t>(n)];
    t.point_world_m = ill.centre_m;
    t.kind = faces[static_cast<std::size_t>(ill.face)].kind;
    t.mechanism = InteractionKind::kDiffuse;
    t.surface_id = ill.face;
    p.order = n + 1;
    out->push_back(p);
  }
}

}  // namespace canyon::channel
