#include "channel/raytrace/ImageMethodTracer.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <Eigen/Geometry>

#include "channel/radio/Constants.h"
#include "channel/raytrace/RayDirection.h"

namespace canyon::channel {
namespace {

constexpr double kFrontEpsM = 1e-9;       // strictly-in-front margin of side tests, m
constexpr double kFaceToleranceM = 1e-9;  // reflection point on a face's boundary counts
constexpr double kBeamToleranceM = 1e-7;  // beam pruning is conservative by this much
constexpr double kMinSegmentM = 1e-6;     // degenerate (zero-length) segments are dropped

std::complex<double> dotReal(const Eigen::Vector3d& a, const Eigen::Vector3cd& b) {
  return a.x() * b.x() + a.y() * b.y() + a.z() * b.z();
}

// Specular reflection of field vector `e` (transverse to unit k_in) off a plane of unit
// normal `n` (k_in . n < 0): TE part along s = k_in x n, TM part from p = s x k_in to
// p' = s x k_out, the convention of Material.h.
void reflectField(const Eigen::Vector3d& k_in, const Eigen::Vector3d& n,
                  const FresnelCoefficients& gamma, Eigen::Vector3cd* e) {
  Eigen::Vector3d s = k_in.cross(n);
  const double s_norm = s.norm();
  if (s_norm < 1e-12) {
    s = k_in.unitOrthogonal();  // normal incidence: TE = -TM, any s gives the same result
  } else {
    s /= s_norm;
  }
  const Eigen::Vector3d k_out = k_in - 2.0 * k_in.dot(n) * n;
  const Eigen::Vector3d p_in = s.cross(k_in);
  const Eigen::Vector3d p_out = s.cross(k_out);
  const std::complex<double> e_s = dotReal(s, *e);
  const std::complex<double> e_p = dotReal(p_in, *e);
  for (int i = 0; i < 3; ++i) (*e)(i) = gamma.te * e_s * s(i) + gamma.tm * e_p * p_out(i);
}

bool materialOk(MaterialId id, const ImageMethodTracerOptions& o, const std::string& field,
                std::string* why) {
  ElectricalProperties props;
  std::string reason;
  if (evaluateMaterial(id, o.carrier_hz, o.extrapolate_materials, &props, &reason)) return true;
  if (why) *why = field + ": " + reason;
  return false;
}

}  // namespace

bool ImageMethodTracerOptions::IsValid(std::string* why) const {
  auto bad = [why](const std::string& message) {
    if (why) *why = "ImageMethodTracerOptions." + message;
    return false;
  };
  if (!std::isfinite(carrier_hz) || !(carrier_hz > 0.0)) {
    std::ostringstream msg;
    msg << "carrier_hz = " << carrier_hz << " must be a finite frequency > 0 Hz";
    return bad(msg.str());
  }
  if (max_order < 0 || max_order > kMaxReflectionOrder)
    return bad("max_order = " + std::to_string(max_order) + " is out of range [0, " +
               std::to_string(kMaxReflectionOrder) + "]");
  if (num_threads < 0)
    return bad("num_threads = " + std::to_string(num_threads) + " must be >= 0 (0 = default)");
  if (std::isnan(min_path_gain_db) || min_path_gain_db == std::numeric_limits<double>::infinity())
    return bad("min_path_gain_db must be a number of dB or -inf (off)");
  if (!(tile_size_m >= 0.05 && tile_size_m <= 20.0)) {
    std::ostringstream msg;
    msg << "tile_size_m = " << tile_size_m << " is out of range [0.05, 20] m";
    return bad(msg.str());
  }
  for (const auto& [name, db] :
       {std::pair<const char*, double>{"diffuse_min_gain_db", diffuse_min_gain_db},
        {"diffraction_min_gain_db", diffraction_min_gain_db}}) {
    if (!std::isfinite(db) || !(db < 0.0)) {
      std::ostringstream msg;
      msg << name << " = " << db << " must be a finite number of dB < 0";
      return bad(msg.str());
    }
  }
  if (diffuse_max_paths < 1 || diffuse_max_paths > 4096)
    return bad("diffuse_max_paths = " + std::to_string(diffuse_max_paths) +
               " is out of range [1, 4096]");
  if (diffraction_max_paths < 1 || diffraction_max_paths > 4096)
    return bad("diffraction_max_paths = " + std::to_string(diffraction_max_paths) +
               " is out of range [1, 4096]");
  for (const auto& [name, value, hi] :
       {std::tuple<const char*, double, double>{"ego_length_m", ego_length_m, 30.0},
        {"ego_width_m", ego_width_m, 5.0},
        {"ego_height_m", ego_height_m, 5.0}}) {
    if (!(value > 0.0 && value <= hi)) {
      std::ostringstream msg;
      msg << name << " = " << value << " is out of range (0, " << hi << "] m";
      return bad(msg.str());
    }
  }
  std::string er_why;
  if (!ground_scattering.IsValid(&er_why, "ground_scattering.")) return bad(er_why);
  if (!vehicle_scattering.IsValid(&er_why, "vehicle_scattering.")) return bad(er_why);
  if (!concrete_scattering.IsValid(&er_why, "concrete_scattering.")) return bad(er_why);
  if (!glass_scattering.IsValid(&er_why, "glass_scattering.")) return bad(er_why);
  if (reflect_off_ground &&
      !materialOk(ground_material, *this, "ImageMethodTracerOptions.ground_material", why))
    return false;
  if (reflect_off_vehicles &&
      !materialOk(vehicle_material, *this, "ImageMethodTracerOptions.vehicle_material", why))
    return false;
  return true;
}

bool ImageMethodTracerOptions::IsValidFor(const Scene& scene, std::string* why) const {
  if (!IsValid(why)) return false;
  if (!reflect_off_buildings) return true;
  for (const Building& b : scene.buildings()) {
    if (!materialOk(b.material, *this, "building '" + b.id + "' material", why)) return false;
  }
  return true;
}

ImageMethodTracer::ImageMethodTracer(Scene scene, radio::BsArray bs, radio::EgoArrayLayout layout,
                                     ImageMethodTracerOptions options)
    : scene_(std::move(scene)), bs_(std::move(bs)), layout_(std::move(layout)), options_(options) {
  std::string why;
  if (!options_.IsValidFor(scene_, &why)) throw std::invalid_argument(why);
  if (options_.ego_body) {
    // An array inside its own body would receive nothing; on the outline is where it belongs.
    constexpr double kTolM = 1e-9;
    for (const radio::RoofArray& a : layout_.arrays) {
      const bool inside = std::abs(a.offset_vehicle_m.x()) < 0.5 * options_.ego_length_m - kTolM &&
                          std::abs(a.offset_vehicle_m.y()) < 0.5 * options_.ego_width_m - kTolM &&
                          layout_.height_m < options_.ego_height_m - kTolM;
      if (inside) {
        std::ostringstream msg;
        msg << "ImageMethodTracerOptions.ego_body: array '" << a.name << "' at ("
            << a.offset_vehicle_m.x() << ", " << a.offset_vehicle_m.y() << ", " << layout_.height_m
            << ") m lies inside the ego's body (" << options_.ego_length_m << " x "
            << options_.ego_width_m << " x " << options_.ego_height_m
            << " m); the arrays must be on or outside it";
        throw std::invalid_argument(msg.str());
      }
    }
  }
  wavelength_m_ = kSpeedOfLight_mps / options_.carrier_hz;
  min_power_linear_ = std::pow(10.0, 0.1 * options_.min_path_gain_db);
  for (int m = 0; m < kNumMaterials; ++m) {
    ElectricalProperties props;
    // Materials unused by this scene may be out of range; they are never looked up.
    if (evaluateMaterial(static_cast<MaterialId>(m), options_.carrier_hz,
                         options_.extrapolate_materials, &props, nullptr))
      eta_by_material_[static_cast<std::size_t>(m)] = props.complex_permittivity;
    else
      eta_by_material_[static_cast<std::size_t>(m)] = std::complex<double>(std::nan(""), 0.0);
  }
  ground_eta_ = eta_by_material_[static_cast<std::size_t>(options_.ground_material)];
  vehicle_eta_ = eta_by_material_[static_cast<std::size_t>(options_.vehicle_material)];

  // Fresnel coefficients of a face, by value (no reference to this tracer).
  const auto etas = eta_by_material_;
  const std::complex<double> ground_eta = ground_eta_, vehicle_eta = vehicle_eta_;
  auto fresnel = [etas, ground_eta, vehicle_eta](const Face& f, double cos_incidence) {
    const std::complex<double> eta = f.kind == SurfaceKind::kGround ? ground_eta
                                     : f.kind == SurfaceKind::kVehicle
                                         ? vehicle_eta
                                         : etas[static_cast<std::size_t>(f.material)];
    return fresnelReflection(eta, cos_incidence);
  };
  if (options_.diffuse) {
    DiffuseSettings ds;
    ds.ground = options_.ground_scattering;
    ds.vehicle = options_.vehicle_scattering;
    ds.concrete = options_.concrete_scattering;
    ds.glass = options_.glass_scattering;
    for (int f = 0; f < scene_.numStaticFaces(); ++f) {
      const Face& face = scene_.faces()[static_cast<std::size_t>(f)];
      static_roughness_.push_back(erSpecularFactor(faceScattering(scene_, face, ds)));
    }
    vehicle_roughness_ = erSpecularFactor(options_.vehicle_scattering);
    ds.wavelength_m = wavelength_m_;
    ds.tile_size_m = options_.tile_size_m;
    ds.two_hop = options_.diffuse_two_hop;
    ds.tile_buildings = options_.reflect_off_buildings;
    ds.tile_ground = options_.reflect_off_ground;
    ds.tile_vehicles = options_.reflect_off_vehicles;
    ds.bs_pattern = options_.bs_pattern;
    ds.ego_pattern = options_.ego_pattern;
    ds.min_power_linear =
        std::max(min_power_linear_, std::pow(10.0, 0.1 * options_.diffuse_min_gain_db));
    ds.max_paths = options_.diffuse_max_paths;
    diffuse_ = std::make_unique<DiffuseScatterer>(scene_, bs_, ds, fresnel);
  }
  if (options_.diffraction) {
    DiffractionSettings es;
    es.wavelength_m = wavelength_m_;
    es.building_edges = true;
    es.vehicle_edges = true;
    es.bs_pattern = options_.bs_pattern;
    es.ego_pattern = options_.ego_pattern;
    es.min_power_linear =
        std::max(min_power_linear_, std::pow(10.0, 0.1 * options_.diffraction_min_gain_db));
    es.max_paths = options_.diffraction_max_paths;
    diffractor_ = std::make_unique<EdgeDiffractor>(scene_, bs_, es, fresnel);
  }
}

double ImageMethodTracer::roughnessFactor(const Face& face, int face_index) const {
  if (!options_.diffuse) return 1.0;
  if (face.kind == SurfaceKind::kVehicle ||
      face_index >= static_cast<int>(static_roughness_.size()))
    return vehicle_roughness_;
  return static_roughness_[static_cast<std::size_t>(face_index)];
}

std::complex<double> ImageMethodTracer::faceEta(const Face& face) const {
  switch (face.kind) {
    case SurfaceKind::kGround:
      return ground_eta_;
    case SurfaceKind::kVehicle:
      return vehicle_eta_;
    default:
      return eta_by_material_[static_cast<std::size_t>(face.material)];
  }
}

int ImageMethodTracer::threadCount() const {
#ifdef _OPENMP
  return options_.num_threads > 0 ? options_.num_threads : omp_get_max_threads();
#else
  return 1;
#endif
}

void ImageMethodTracer::FaceTable::clear() {
  for (std::vector<double>* v : {&nx, &ny, &nz, &offset, &cx, &cy, &cz, &radius}) v->clear();
  face.clear();
  leaf_ok.clear();
}

void ImageMethodTracer::GroupTable::clear() {
  for (std::vector<double>* v : {&cx, &cy, &cz, &radius}) v->clear();
  begin.clear();
  end.clear();
}

bool ImageMethodTracer::beamTouchesFace(const ImageNode& parent, int table_index,
                                        const Face& face) const {
  const std::size_t i = static_cast<std::size_t>(table_index);
  const Eigen::Vector3d centre(faces_.cx[i], faces_.cy[i], faces_.cz[i]);
  const double radius = faces_.radius[i];
  for (int p = parent.plane_begin; p < parent.plane_begin + parent.plane_count; ++p) {
    const Plane& plane = planes_[static_cast<std::size_t>(p)];
    // Bounding sphere first: wholly outside rejects, wholly inside accepts this plane.
    const double centre_side = plane.normal.dot(centre) + plane.offset;
    if (centre_side < -radius - kBeamToleranceM) return false;
    if (centre_side >= radius) continue;
    // The convex face is outside the beam if all its corners are outside one bounding plane.
    double best = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& c : face.corners_world_m)
      best = std::max(best, plane.normal.dot(c) + plane.offset);
    if (best <= -kBeamToleranceM) return false;
  }
  return true;
}

bool ImageMethodTracer::sphereInLeafBeam(const Eigen::Vector3d& image, const Face& face,
                                         const Eigen::Vector3d& centre, double radius) {
  if (face.unbounded) return true;
  // Rays from the image through the face's rectangle: bounded by the planes through the
  // image and each edge. The sphere misses them if it is wholly outside one plane.
  const Eigen::Vector3d face_centre = 0.25 * (face.corners_world_m[0] + face.corners_world_m[1] +
                                              face.corners_world_m[2] + face.corners_world_m[3]);
  const Eigen::Vector3d to_face = face_centre - image;
  const Eigen::Vector3d to_sphere = centre - image;
  for (int j = 0; j < 4; ++j) {
    const Eigen::Vector3d a = face.corners_world_m[static_cast<std::size_t>(j)] - image;
    const Eigen::Vector3d b = face.corners_world_m[static_cast<std::size_t>((j + 1) % 4)] - image;
    const Eigen::Vector3d m = a.cross(b);
    const double inward = m.dot(to_face) >= 0.0 ? 1.0 : -1.0;
    const double s = inward * m.dot(to_sphere);
    // Outside by more than the radius: s < -radius |m| (compared squared, no root).
    if (s < 0.0 && s * s > radius * radius * m.squaredNorm() * (1.0 + 1e-9) + 1e-18) return false;
  }
  return true;
}

void ImageMethodTracer::collectFaces() {
  const std::vector<Face>& faces = scene_.faces();
  faces_.clear();
  groups_.clear();
  rects_.resize(faces.size());
  const int n = static_cast<int>(faces.size());
  for (int f = 0; f < n; ++f) {
    const Face& face = faces[static_cast<std::size_t>(f)];
    rects_[static_cast<std::size_t>(f)] =
        FaceRect{face.normal_world.x(),   face.normal_world.y(),   face.normal_world.z(),
                 face.plane_offset_m,     face.origin_world_m.x(), face.origin_world_m.y(),
                 face.origin_world_m.z(), face.axis_u_world.x(),   face.axis_u_world.y(),
                 face.axis_u_world.z(),   face.axis_v_world.x(),   face.axis_v_world.y(),
                 face.axis_v_world.z(),   face.length_u_m,         face.length_v_m};
  }
  // Objects: runs of faces with the same kind and owner (a building, a vehicle, the ground).
  int f = 0;
  while (f < n) {
    const Face& first = faces[static_cast<std::size_t>(f)];
    int end = f + 1;
    while (end < n && faces[static_cast<std::size_t>(end)].kind == first.kind &&
           faces[static_cast<std::size_t>(end)].owner == first.owner)
      ++end;
    const bool active = (first.kind == SurfaceKind::kGround && options_.reflect_off_ground) ||
                        (first.kind == SurfaceKind::kBuilding && options_.reflect_off_buildings) ||
                        (first.kind == SurfaceKind::kVehicle && options_.reflect_off_vehicles);
    if (active) {
      Eigen::Vector3d lo = first.corners_world_m[0], hi = first.corners_world_m[0];
      groups_.begin.push_back(static_cast<int>(faces_.face.size()));
      for (int g = f; g < end; ++g) {
        const Face& face = faces[static_cast<std::size_t>(g)];
        Eigen::Vector3d face_lo = face.corners_world_m[0], face_hi = face.corners_world_m[0];
        for (const Eigen::Vector3d& c : face.corners_world_m) {
          face_lo = face_lo.cwiseMin(c);
          face_hi = face_hi.cwiseMax(c);
        }
        lo = lo.cwiseMin(face_lo);
        hi = hi.cwiseMax(face_hi);
        const Eigen::Vector3d face_centre = 0.5 * (face_lo + face_hi);
        faces_.nx.push_back(face.normal_world.x());
        faces_.ny.push_back(face.normal_world.y());
        faces_.nz.push_back(face.normal_world.z());
        faces_.offset.push_back(face.plane_offset_m);
        faces_.cx.push_back(face_centre.x());
        faces_.cy.push_back(face_centre.y());
        faces_.cz.push_back(face_centre.z());
        faces_.radius.push_back(0.5 * (face_hi - face_lo).norm());
        // A path can end on this face only if a receiver (inside the arrays' sphere) is in
        // front of it.
        faces_.leaf_ok.push_back(
            face.normal_world.dot(rx_centre_world_m_) - face.plane_offset_m > -rx_radius_m_ ? 1
                                                                                            : 0);
        faces_.face.push_back(g);
      }
      groups_.end.push_back(static_cast<int>(faces_.face.size()));
      const Eigen::Vector3d centre = 0.5 * (lo + hi);
      groups_.cx.push_back(centre.x());
      groups_.cy.push_back(centre.y());
      groups_.cz.push_back(centre.z());
      groups_.radius.push_back(0.5 * (hi - lo).norm());
    }
    f = end;
  }
  stats_.faces = static_cast<int>(faces_.face.size());
}

void ImageMethodTracer::expandParents(std::size_t parent_begin, std::size_t parent_end, int order,
                                      TreeChunk* out) const {
  const std::vector<Face>& faces = scene_.faces();
  const bool leaf = order == options_.max_order;
  const int num_groups = static_cast<int>(groups_.cx.size());
  out->group_clear.resize(static_cast<std::size_t>(num_groups));
  out->group_candidates.resize(static_cast<std::size_t>(num_groups));
  for (std::size_t p = parent_begin; p < parent_end; ++p) {
    const ImageNode& parent = nodes_[p];
    const double px = parent.image_world_m.x(), py = parent.image_world_m.y(),
                 pz = parent.image_world_m.z();
    // Objects (vectorisable): how far inside the parent's beam each bounding sphere reaches.
    double* __restrict clear = out->group_clear.data();
    for (int g = 0; g < num_groups; ++g) clear[g] = std::numeric_limits<double>::infinity();
    const double* __restrict cx = groups_.cx.data();
    const double* __restrict cy = groups_.cy.data();
    const double* __restrict cz = groups_.cz.data();
    const double* __restrict r = groups_.radius.data();
    for (int q = parent.plane_begin; q < parent.plane_begin + parent.plane_count; ++q) {
      const Plane& pl = planes_[static_cast<std::size_t>(q)];
      const double a = pl.normal.x(), b = pl.normal.y(), c = pl.normal.z(), d = pl.offset;
      for (int g = 0; g < num_groups; ++g)
        clear[g] = std::min(clear[g], a * cx[g] + b * cy[g] + c * cz[g] + d + r[g]);
    }
    int num_candidates = 0;
    int* __restrict candidates = out->group_candidates.data();
    for (int g = 0; g < num_groups; ++g) {
      candidates[num_candidates] = g;
      num_candidates += clear[g] >= -kBeamToleranceM ? 1 : 0;
    }
    const double* __restrict nx = faces_.nx.data();
    const double* __restrict ny = faces_.ny.data();
    const double* __restrict nz = faces_.nz.data();
    const double* __restrict off = faces_.offset.data();
    const int* __restrict leaf_ok = faces_.leaf_ok.data();
    const int* __restrict face_of = faces_.face.data();
    for (int gc = 0; gc < num_candidates; ++gc) {
      const std::size_t g = static_cast<std::size_t>(candidates[gc]);
      for (int i = groups_.begin[g]; i < groups_.end[g]; ++i) {
        const int f = face_of[i];
        // The (virtual) source strictly in front of the face; for a last bounce, a receiver
        // possibly in front too.
        const double side = nx[i] * px + ny[i] * py + nz[i] * pz - off[i];
        if ((side <= kFrontEpsM) | (leaf & (leaf_ok[i] == 0)) | (f == parent.face)) continue;
        const Face& face = faces[static_cast<std::size_t>(f)];
        ImageNode child;
        child.image_world_m = parent.image_world_m - 2.0 * side * face.normal_world;
        // A last bounce must be able to reach a receiver inside the arrays' sphere (the more
        // selective test, so first).
        if (leaf && !sphereInLeafBeam(child.image_world_m, face, rx_centre_world_m_, rx_radius_m_))
          continue;
        // The face itself must meet the beam of rays leaving the parent's face.
        if (parent.face >= 0 && !beamTouchesFace(parent, i, face)) continue;
        child.face = f;
        child.parent = static_cast<int>(p);
        child.order = order;
        child.plane_begin = static_cast<int>(out->planes.size());  // chunk-local until merged
        if (!leaf) {
          // Beam of the reflected rays: in front of the face, and inside the planes through
          // the image and each edge of the face's rectangle.
          Plane front;
          front.normal = face.normal_world;
          front.offset = -face.plane_offset_m;
          out->planes.push_back(front);
          if (!face.unbounded) {
            const Eigen::Vector3d centre =
                0.25 * (face.corners_world_m[0] + face.corners_world_m[1] +
                        face.corners_world_m[2] + face.corners_world_m[3]);
            for (int j = 0; j < 4; ++j) {
              const Eigen::Vector3d a =
                  face.corners_world_m[static_cast<std::size_t>(j)] - child.image_world_m;
              const Eigen::Vector3d b =
                  face.corners_world_m[static_cast<std::size_t>((j + 1) % 4)] - child.image_world_m;
              Eigen::Vector3d m = a.cross(b);
              const double norm = m.norm();
              if (norm < 1e-12) continue;
              m /= norm;
              if (m.dot(centre - child.image_world_m) < 0.0) m = -m;
              Plane side_plane;
              side_plane.normal = m;
              side_plane.offset = -m.dot(child.image_world_m);
              out->planes.push_back(side_plane);
            }
          }
        }
        child.plane_count = static_cast<int>(out->planes.size()) - child.plane_begin;
        out->nodes.push_back(child);
      }
    }
  }
}

void ImageMethodTracer::buildImageTree(int threads) {
  stats_.image_nodes.fill(0);
  nodes_.clear();
  planes_.clear();
  ImageNode root;
  root.image_world_m = bs_.position_world_m;
  nodes_.push_back(root);
  stats_.image_nodes[0] = 1;
  if (static_cast<int>(chunks_.size()) < threads) chunks_.resize(static_cast<std::size_t>(threads));
  std::size_t level_begin = 0, level_end = 1;
  for (int order = 1; order <= options_.max_order; ++order) {
    // Contiguous ranges of parents per thread, concatenated in order: the node order (and so
    // every result) is the serial one whatever the thread count.
    const std::size_t parents = level_end - level_begin;
    const int chunks = parents >= 32 ? threads : 1;
#pragma omp parallel for num_threads(chunks) schedule(static, 1) if (chunks > 1)
    for (int c = 0; c < chunks; ++c) {
      TreeChunk& chunk = chunks_[static_cast<std::size_t>(c)];
      chunk.nodes.clear();
      chunk.planes.clear();
      const std::size_t b =
          level_begin + parents * static_cast<std::size_t>(c) / static_cast<std::size_t>(chunks);
      const std::size_t e = level_begin + parents * static_cast<std::size_t>(c + 1) /
                                              static_cast<std::size_t>(chunks);
      expandParents(b, e, order, &chunk);
    }
    for (int c = 0; c < chunks; ++c) {
      const TreeChunk& chunk = chunks_[static_cast<std::size_t>(c)];
      const int plane_base = static_cast<int>(planes_.size());
      planes_.insert(planes_.end(), chunk.planes.begin(), chunk.planes.end());
      for (ImageNode node : chunk.nodes) {
        node.plane_begin += plane_base;
        nodes_.push_back(node);
      }
    }
    level_begin = level_end;
    level_end = nodes_.size();
    stats_.image_nodes[static_cast<std::size_t>(order)] = static_cast<int>(level_end - level_begin);
  }
}

bool ImageMethodTracer::tracePath(const ImageNode& leaf, const Eigen::Vector3d& rx,
                                  double rx_boresight_az_rad, ArrayScratch* scratch,
                                  Path* path) const {
  const std::vector<Face>& faces = scene_.faces();
  const int k = leaf.order;
  const Eigen::Vector3d& tx = bs_.position_world_m;

  // Back-track from the receiver through the images: reflection point i is where the line
  // from image i to the next point crosses face i's plane; it must lie inside the face.
  Eigen::Vector3d target = rx;
  const ImageNode* node = &leaf;
  for (int i = k - 1; i >= 0; --i) {
    const Face& f = faces[static_cast<std::size_t>(node->face)];
    const Eigen::Vector3d d = target - node->image_world_m;
    const double den = f.normal_world.dot(d);
    if (den <= 0.0) return false;
    const double t = (f.plane_offset_m - f.normal_world.dot(node->image_world_m)) / den;
    if (!(t > 0.0 && t < 1.0)) return false;
    const Eigen::Vector3d p = node->image_world_m + t * d;
    if (!scene_.faceContains(node->face, p, kFaceToleranceM)) return false;
    scratch->points[static_cast<std::size_t>(i)] = p;
    scratch->faces[static_cast<std::size_t>(i)] = node->face;
    target = p;
    node = &nodes_[static_cast<std::size_t>(node->parent)];
  }
  auto pointAt = [&](int i) -> const Eigen::Vector3d& {
    return i < 0 ? tx : (i >= k ? rx : scratch->points[static_cast<std::size_t>(i)]);
  };
  // Both ends of every bounce strictly on the face's front side.
  for (int i = 0; i < k; ++i) {
    const Face& f = faces[static_cast<std::size_t>(scratch->faces[static_cast<std::size_t>(i)])];
    if (f.normal_world.dot(pointAt(i - 1)) - f.plane_offset_m <= kFrontEpsM ||
        f.normal_world.dot(pointAt(i + 1)) - f.plane_offset_m <= kFrontEpsM)
      return false;
  }

  // Length and polarisation: vertical at the BS, carried through every bounce (Material.h).
  double length_m = 0.0;
  Eigen::Vector3d k_first = Eigen::Vector3d::Zero();
  Eigen::Vector3d k_in = Eigen::Vector3d::Zero();
  Eigen::Vector3cd field = Eigen::Vector3cd::Zero();
  for (int i = 0; i <= k; ++i) {
    const Eigen::Vector3d seg = pointAt(i) - pointAt(i - 1);
    const double seg_len = seg.norm();
    if (seg_len < kMinSegmentM) return false;
    length_m += seg_len;
    k_in = seg / seg_len;
    if (i == 0) {
      k_first = k_in;
      field = verticalPolarisation(k_in).cast<std::complex<double>>();
    }
    if (i < k) {  // bounce i ends this segment
      const Face& f = faces[static_cast<std::size_t>(scratch->faces[static_cast<std::size_t>(i)])];
      const double cos_inc = std::clamp(-k_in.dot(f.normal_world), 0.0, 1.0);
      FresnelCoefficients gamma = fresnelReflection(faceEta(f), cos_inc);
      if (options_.diffuse) {  // a rough face keeps sqrt(1 - S^2) of the specular field
        const double r = roughnessFactor(f, scratch->faces[static_cast<std::size_t>(i)]);
        gamma.te *= r;
        gamma.tm *= r;
      }
      reflectField(k_in, f.normal_world, gamma, &field);
    }
  }
  // Received: projection on the receiver's vertical polarisation.
  const std::complex<double> polarisation = dotReal(verticalPolarisation(k_in), field);

  const Eigen::Vector3d aoa_dir = -k_in;  // from the array back along the last segment
  path->aod_az_rad = azimuthOf(k_first);
  path->aod_el_rad = elevationOf(k_first);
  path->aoa_az_rad = azimuthOf(aoa_dir);
  path->aoa_el_rad = elevationOf(aoa_dir);
  const double g_bs = elementPowerGain(options_.bs_pattern, path->aod_az_rad, path->aod_el_rad,
                                       bs_.boresight_az_world_rad);
  const double g_rx = elementPowerGain(options_.ego_pattern, path->aoa_az_rad, path->aoa_el_rad,
                                       rx_boresight_az_rad);
  const double amplitude = wavelength_m_ / (4.0 * kPi * length_m) * std::sqrt(g_bs * g_rx);
  // exp(-j 2 pi L / lambda), the phase reduced first for accuracy.
  const double phase = -2.0 * kPi * std::fmod(length_m / wavelength_m_, 1.0);
  path->gain = amplitude * polarisation * std::polar(1.0, phase);
  // Zero: behind a body-mounted element (ElementPattern::k3gpp38901OnBody), nothing arrives.
  if (!(std::norm(path->gain) > 0.0) || std::norm(path->gain) < min_power_linear_) return false;

  // Blockage of every segment, ignoring the pieces the segment's end faces bound.
  for (int i = 0; i <= k; ++i) {
    const int face_a = i > 0 ? scratch->faces[static_cast<std::size_t>(i - 1)] : -1;
    const int face_b = i < k ? scratch->faces[static_cast<std::size_t>(i)] : -1;
    if (scene_.segmentBlocked(pointAt(i - 1), pointAt(i), face_a, face_b)) return false;
  }

  path->delay_s = length_m / kSpeedOfLight_mps;
  path->order = k;
  for (int i = 0; i < kMaxReflectionOrder; ++i) {
    Interaction& inter = path->interactions[static_cast<std::size_t>(i)];
    if (i < k) {
      const int f = scratch->faces[static_cast<std::size_t>(i)];
      inter.point_world_m = scratch->points[static_cast<std::size_t>(i)];
      inter.kind = faces[static_cast<std::size_t>(f)].kind;
      inter.mechanism = InteractionKind::kReflection;
      inter.surface_id = f;
    } else {
      inter = Interaction{};
    }
  }
  return true;
}

void ImageMethodTracer::traceArray(int array, const Eigen::Vector3d& rx, double rx_boresight_az_rad,
                                   std::vector<Path>* out) {
  out->clear();
  ArrayScratch& scratch = scratch_[static_cast<std::size_t>(array)];
  const int num_nodes = static_cast<int>(nodes_.size());
  scratch.candidates.resize(static_cast<std::size_t>(num_nodes));
  // Prefilter (branch-free): the last bounce of every node, i.e. where the line from the
  // node's image to the receiver crosses the last face's plane, must fall inside the face's
  // rectangle, with the receiver in front. tracePath repeats the exact test.
  int count = 1;
  scratch.candidates[0] = 0;  // node 0 is the LOS: no bounce
  {
    const double rx_x = rx.x(), rx_y = rx.y(), rx_z = rx.z();
    const double tol = kFaceToleranceM;
    const ImageNode* __restrict nodes = nodes_.data();
    const FaceRect* __restrict rects = rects_.data();
    int* __restrict candidates = scratch.candidates.data();
    for (int i = 1; i < num_nodes; ++i) {
      const ImageNode& n = nodes[i];
      const FaceRect& b = rects[n.face];
      const double ix = n.image_world_m.x(), iy = n.image_world_m.y(), iz = n.image_world_m.z();
      const double dx = rx_x - ix, dy = rx_y - iy, dz = rx_z - iz;
      const double rx_side = b.nx * rx_x + b.ny * rx_y + b.nz * rx_z - b.offset;
      const double den = b.nx * dx + b.ny * dy + b.nz * dz;
      const double num = b.offset - (b.nx * ix + b.ny * iy + b.nz * iz);
      const double t = num / (den > 1e-300 ? den : 1.0);
      const double qx = ix + t * dx - b.ox, qy = iy + t * dy - b.oy, qz = iz + t * dz - b.oz;
      const double u = qx * b.ux + qy * b.uy + qz * b.uz;
      const double v = qx * b.vx + qy * b.vy + qz * b.vz;
      const bool ok = (rx_side > kFrontEpsM) & (den > 1e-300) & (u >= -tol) & (u <= b.lu + tol) &
                      (v >= -tol) & (v <= b.lv + tol);
      candidates[count] = i;
      count += ok ? 1 : 0;
    }
  }
  int tested = 0;
  Path path;
  for (int c = 0; c < count; ++c) {
    const ImageNode& node =
        nodes_[static_cast<std::size_t>(scratch.candidates[static_cast<std::size_t>(c)])];
    ++tested;
    if (tracePath(node, rx, rx_boresight_az_rad, &scratch, &path)) out->push_back(path);
  }
  if (diffuse_) diffuse_->addPaths(scene_, array, rx, rx_boresight_az_rad, out);
  if (diffractor_) diffractor_->addPaths(scene_, array, rx, rx_boresight_az_rad, out);
  // Strongest first; ties broken by delay then order, so the order is fully determined.
  std::sort(out->begin(), out->end(), [](const Path& a, const Path& b) {
    const double pa = std::norm(a.gain), pb = std::norm(b.gain);
    if (pa != pb) return pa > pb;
    if (a.delay_s != b.delay_s) return a.delay_s < b.delay_s;
    return a.order < b.order;
  });
  std::array<int, kMaxReflectionOrder + 1>& counts = stats_.paths[static_cast<std::size_t>(array)];
  counts.fill(0);
  for (const Path& p : *out) ++counts[static_cast<std::size_t>(p.order)];
  stats_.backtracked[static_cast<std::size_t>(array)] = tested;
}

void ImageMethodTracer::paths(const TrafficSnapshot& snapshot, PathSet* out) {
  assert(out != nullptr);
  scene_.setVehicles(snapshot.others);
  const Eigen::Vector2d& centre = snapshot.ego.center_world_m;
  const double heading = snapshot.ego.heading_rad;
  if (options_.ego_body) {
    VehicleBox body;
    body.center_world_m = centre;
    body.heading_rad = heading;
    body.length_m = options_.ego_length_m;
    body.width_m = options_.ego_width_m;
    body.height_m = options_.ego_height_m;
    scene_.addEgoBody(body);
  }
  // Sphere around the 4 arrays, for pruning the last reflection.
  rx_centre_world_m_ = Eigen::Vector3d(centre.x(), centre.y(), layout_.height_m);
  rx_radius_m_ = 0.0;
  for (const radio::RoofArray& a : layout_.arrays)
    rx_radius_m_ = std::max(rx_radius_m_, a.offset_vehicle_m.norm());
  rx_radius_m_ += 1e-6;
  if (diffuse_) diffuse_->beginStep(scene_);
  if (diffractor_) diffractor_->beginStep(scene_);
  collectFaces();
  [[maybe_unused]] const int threads = threadCount();
  buildImageTree(threads);
#pragma omp parallel for num_threads(threads) schedule(static, 1) if (threads > 1)
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    traceArray(a, layout_.worldPosition(a, centre, heading), layout_.worldBoresightAz(a, heading),
               &(*out)[static_cast<std::size_t>(a)]);
  }
}

}  // namespace canyon::channel
