#include "channel/raytrace/Scene.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>

namespace canyon::channel {
namespace {

constexpr double kDuplicateVertexM = 1e-9;
constexpr double kHuge = 1e7;  // extent of the unbounded ground's pruning rectangle, m

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double signedArea(const std::vector<Eigen::Vector2d>& p) {
  double twice = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) twice += cross2(p[i], p[(i + 1) % p.size()]);
  return 0.5 * twice;
}

// Closed segments p1-p2 and q1-q2 share at least one point.
bool segmentsIntersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                       const Eigen::Vector2d& q1, const Eigen::Vector2d& q2) {
  const double d1 = cross2(q2 - q1, p1 - q1);
  const double d2 = cross2(q2 - q1, p2 - q1);
  const double d3 = cross2(p2 - p1, q1 - p1);
  const double d4 = cross2(p2 - p1, q2 - p1);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto onSegment = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                      const Eigen::Vector2d& x) {
    return std::min(a.x(), b.x()) - 1e-12 <= x.x() && x.x() <= std::max(a.x(), b.x()) + 1e-12 &&
           std::min(a.y(), b.y()) - 1e-12 <= x.y() && x.y() <= std::max(a.y(), b.y()) + 1e-12;
  };
  const double eps = 1e-12;
  if (std::abs(d1) <= eps && onSegment(q1, q2, p1)) return true;
  if (std::abs(d2) <= eps && onSegment(q1, q2, p2)) return true;
  if (std::abs(d3) <= eps && onSegment(p1, p2, q1)) return true;
  if (std::abs(d4) <= eps && onSegment(p1, p2, q2)) return true;
  return false;
}

bool isConvexCcw(const std::vector<Eigen::Vector2d>& p) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e0 = p[(i + 1) % n] - p[i];
    const Eigen::Vector2d e1 = p[(i + 2) % n] - p[(i + 1) % n];
    if (cross2(e0, e1) < -1e-12 * e0.norm() * e1.norm()) return false;
  }
  return true;
}

bool pointInTriangle(const Eigen::Vector2d& x, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                     const Eigen::Vector2d& c) {
  return cross2(b - a, x - a) >= 0.0 && cross2(c - b, x - b) >= 0.0 && cross2(a - c, x - c) >= 0.0;
}

// Ear clipping of a simple counter-clockwise polygon into triangles of vertex indices.
std::vector<std::array<int, 3>> triangulate(const std::vector<Eigen::Vector2d>& p) {
  std::vector<int> ring(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) ring[i] = static_cast<int>(i);
  std::vector<std::array<int, 3>> out;
  while (ring.size() > 3) {
    const std::size_t n = ring.size();
    bool clipped = false;
    for (std::size_t i = 0; i < n && !clipped; ++i) {
      const int ia = ring[(i + n - 1) % n], ib = ring[i], ic = ring[(i + 1) % n];
      const Eigen::Vector2d &a = p[ia], &b = p[ib], &c = p[ic];
      if (cross2(b - a, c - b) <= 0.0) continue;  // reflex or flat vertex: not an ear
      bool empty = true;
      for (int j : ring) {
        if (j == ia || j == ib || j == ic) continue;
        if (pointInTriangle(p[j], a, b, c)) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      out.push_back({ia, ib, ic});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    // A simple polygon always has an ear; only collinear runs get here. Cut a flat vertex.
    if (!clipped) {
      out.push_back({ring[n - 1], ring[0], ring[1]});
      ring.erase(ring.begin());
    }
  }
  out.push_back({ring[0], ring[1], ring[2]});
  return out;
}

void appendConvexBlocker(const std::vector<Eigen::Vector2d>& poly_ccw, double height_m,
                         SurfaceKind kind, int owner, std::vector<Blocker>* blockers,
                         std::vector<HalfPlane2>* edges) {
  Blocker b;
  b.kind = kind;
  b.owner = owner;
  b.edge_begin = static_cast<int>(edges->size());
  Eigen::Vector2d lo = poly_ccw[0], hi = poly_ccw[0];
  for (std::size_t i = 0; i < poly_ccw.size(); ++i) {
    const Eigen::Vector2d& p0 = poly_ccw[i];
    const Eigen::Vector2d& p1 = poly_ccw[(i + 1) % poly_ccw.size()];
    lo = lo.cwiseMin(p0);
    hi = hi.cwiseMax(p0);
    const Eigen::Vector2d d = p1 - p0;
    const double len = d.norm();
    if (len < kDuplicateVertexM) continue;
    HalfPlane2 h;
    h.normal = Eigen::Vector2d(d.y(), -d.x()) / len;  // outward for counter-clockwise
    h.offset_m = h.normal.dot(p0);
    edges->push_back(h);
  }
  b.edge_count = static_cast<int>(edges->size()) - b.edge_begin;
  b.box_min_world_m = Eigen::Vector3d(lo.x(), lo.y(), 0.0);
  b.box_max_world_m = Eigen::Vector3d(hi.x(), hi.y(), height_m);
  blockers->push_back(b);
}

}  // namespace

Scene::Scene() {
  Face ground;
  ground.normal_world = Eigen::Vector3d::UnitZ();
  ground.plane_offset_m = 0.0;
  ground.origin_world_m = Eigen::Vector3d(-kHuge, -kHuge, 0.0);
  ground.axis_u_world = Eigen::Vector3d::UnitX();
  ground.axis_v_world = Eigen::Vector3d::UnitY();
  ground.length_u_m = 2.0 * kHuge;
  ground.length_v_m = 2.0 * kHuge;
  ground.kind = SurfaceKind::kGround;
  ground.unbounded = true;
  finishFace(&ground);
  faces_.push_back(ground);
  num_static_faces_ = 1;
}

void Scene::finishFace(Face* f) {
  const Eigen::Vector3d u = f->axis_u_world * f->length_u_m;
  const Eigen::Vector3d v = f->axis_v_world * f->length_v_m;
  f->corners_world_m = {f->origin_world_m, f->origin_world_m + u, f->origin_world_m + u + v,
                        f->origin_world_m + v};
  f->plane_offset_m = f->normal_world.dot(f->origin_world_m);
}

bool Scene::checkFootprint(const std::vector<Eigen::Vector2d>& footprint_world_m,
                           std::vector<Eigen::Vector2d>* cleaned, std::string* why) {
  std::vector<Eigen::Vector2d> p;
  p.reserve(footprint_world_m.size());
  for (const Eigen::Vector2d& v : footprint_world_m) {
    if (!v.allFinite()) {
      if (why) *why = "footprint has a non-finite coordinate";
      return false;
    }
    if (p.empty() || (v - p.back()).norm() > kDuplicateVertexM) p.push_back(v);
  }
  while (p.size() > 1 && (p.front() - p.back()).norm() <= kDuplicateVertexM) p.pop_back();
  if (p.size() < 3) {
    if (why) *why = "footprint needs at least 3 distinct points";
    return false;
  }
  if (std::abs(signedArea(p)) < 1e-9) {
    if (why) *why = "footprint has zero area";
    return false;
  }
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool adjacent = (j == i + 1) || (i == 0 && j == n - 1);
      const Eigen::Vector2d &a0 = p[i], &a1 = p[(i + 1) % n], &b0 = p[j], &b1 = p[(j + 1) % n];
      if (adjacent) {
        // Adjacent edges share a vertex; they must not fold back onto each other.
        const Eigen::Vector2d da = a1 - a0, db = b1 - b0;
        const bool collinear = std::abs(cross2(da, db)) <= 1e-12 * da.norm() * db.norm();
        const bool shared_is_a1 = (j == i + 1);
        const double dir = shared_is_a1 ? da.dot(db) : db.dot(da);
        if (collinear && dir < 0.0 && n > 3) {
          if (why) *why = "footprint folds back on itself (not a simple polygon)";
          return false;
        }
        continue;
      }
      if (segmentsIntersect(a0, a1, b0, b1)) {
        if (why) *why = "footprint edges cross (not a simple polygon)";
        return false;
      }
    }
  }
  if (cleaned) *cleaned = std::move(p);
  return true;
}

int Scene::addBuilding(Building building) {
  assert(numVehicles() == 0 && static_cast<int>(faces_.size()) == num_static_faces_ &&
         "add buildings before vehicles");
  std::vector<Eigen::Vector2d> poly;
  [[maybe_unused]] const bool ok = checkFootprint(building.footprint_world_m, &poly, nullptr);
  assert(ok && "invalid footprint: validate with Scene::checkFootprint first");
  assert(building.height_m > 0.0 && std::isfinite(building.height_m));
  if (signedArea(poly) < 0.0) std::reverse(poly.begin(), poly.end());  // make it CCW
  building.footprint_world_m = poly;
  const int index = static_cast<int>(buildings_.size());
  const double h = building.height_m;

  // Convex pieces: the footprint itself, or its ear-clipping triangles.
  const int blocker_begin = static_cast<int>(blockers_.size());
  const std::size_t n = poly.size();
  std::vector<int> piece_of_edge(n, blocker_begin);
  if (isConvexCcw(poly)) {
    appendConvexBlocker(poly, h, SurfaceKind::kBuilding, index, &blockers_, &edges_);
  } else {
    for (const std::array<int, 3>& t : triangulate(poly)) {
      const int piece = static_cast<int>(blockers_.size());
      appendConvexBlocker({poly[t[0]], poly[t[1]], poly[t[2]]}, h, SurfaceKind::kBuilding, index,
                          &blockers_, &edges_);
      // A boundary edge i -> i+1 belongs to the one triangle holding both vertices.
      for (std::size_t i = 0; i < n; ++i) {
        const int a = static_cast<int>(i), b = static_cast<int>((i + 1) % n);
        const bool has_a = t[0] == a || t[1] == a || t[2] == a;
        const bool has_b = t[0] == b || t[1] == b || t[2] == b;
        if (has_a && has_b) piece_of_edge[i] = piece;
      }
    }
  }
  const int blocker_end = static_cast<int>(blockers_.size());

  // Walls: one vertical rectangle per footprint edge, outward normal.
  Eigen::Vector2d lo = poly[0], hi = poly[0];
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p0 = poly[i];
    const Eigen::Vector2d& p1 = poly[(i + 1) % n];
    lo = lo.cwiseMin(p0);
    hi = hi.cwiseMax(p0);
    const Eigen::Vector2d d = p1 - p0;
    const double len = d.norm();
    Face wall;
    wall.kind = SurfaceKind::kBuilding;
    wall.material = building.material;
    wall.owner = index;
    wall.local_index = static_cast<int>(i);
    wall.normal_world = Eigen::Vector3d(d.y() / len, -d.x() / len, 0.0);
    wall.origin_world_m = Eigen::Vector3d(p0.x(), p0.y(), 0.0);
    wall.axis_u_world = Eigen::Vector3d(d.x() / len, d.y() / len, 0.0);
    wall.length_u_m = len;
    wall.axis_v_world = Eigen::Vector3d::UnitZ();
    wall.length_v_m = h;
    wall.blocker_begin = piece_of_edge[i];
    wall.blocker_end = piece_of_edge[i] + 1;
    finishFace(&wall);
    faces_.push_back(wall);
  }
  Face roof;
  roof.kind = SurfaceKind::kBuilding;
  roof.material = building.material;
  roof.owner = index;
  roof.local_index = static_cast<int>(n);
  roof.roof_of_building = index;
  roof.normal_world = Eigen::Vector3d::UnitZ();
  roof.origin_world_m = Eigen::Vector3d(lo.x(), lo.y(), h);
  roof.axis_u_world = Eigen::Vector3d::UnitX();
  roof.length_u_m = hi.x() - lo.x();
  roof.axis_v_world = Eigen::Vector3d::UnitY();
  roof.length_v_m = hi.y() - lo.y();
  roof.blocker_begin = blocker_begin;  // a segment leaving the roof upward enters no piece
  roof.blocker_end = blocker_end;
  finishFace(&roof);
  faces_.push_back(roof);

  buildings_.push_back(std::move(building));
  num_static_faces_ = static_cast<int>(faces_.size());
  num_static_blockers_ = static_cast<int>(blockers_.size());
  num_static_edges_ = static_cast<int>(edges_.size());
  return index;
}

void Scene::addVehicleFace(int vehicle, int local_index, const Eigen::Vector3d& normal,
                           const Eigen::Vector3d& origin, const Eigen::Vector3d& axis_u,
                           double length_u, const Eigen::Vector3d& axis_v, double length_v,
                           int blocker) {
  Face f;
  f.kind = SurfaceKind::kVehicle;
  f.material = MaterialId::kMetal;
  f.owner = vehicle;
  f.local_index = local_index;
  f.normal_world = normal;
  f.origin_world_m = origin;
  f.axis_u_world = axis_u;
  f.length_u_m = length_u;
  f.axis_v_world = axis_v;
  f.length_v_m = length_v;
  f.blocker_begin = blocker;
  f.blocker_end = blocker + 1;
  finishFace(&f);
  faces_.push_back(f);
}

int Scene::appendBoxBlocker(const VehicleBox& v, int owner) {
  assert(v.length_m > 0.0 && v.width_m > 0.0 && v.height_m > 0.0);
  assert(v.center_world_m.allFinite() && std::isfinite(v.heading_rad));
  const double half_l = 0.5 * v.length_m, half_w = 0.5 * v.width_m;
  const Eigen::Vector2d fwd(std::cos(v.heading_rad), std::sin(v.heading_rad));
  const Eigen::Vector2d left(-fwd.y(), fwd.x());
  const Eigen::Vector2d& c = v.center_world_m;
  Blocker b;
  b.kind = SurfaceKind::kVehicle;
  b.owner = owner;
  b.edge_begin = static_cast<int>(edges_.size());
  b.edge_count = 4;
  const std::array<std::pair<Eigen::Vector2d, double>, 4> sides{
      {{fwd, half_l}, {-fwd, half_l}, {-left, half_w}, {left, half_w}}};
  for (const auto& [normal, half] : sides) {
    HalfPlane2 hp;
    hp.normal = normal;
    hp.offset_m = normal.dot(c) + half;
    edges_.push_back(hp);
  }
  const double ex = std::abs(fwd.x()) * half_l + std::abs(left.x()) * half_w;
  const double ey = std::abs(fwd.y()) * half_l + std::abs(left.y()) * half_w;
  b.box_min_world_m = Eigen::Vector3d(c.x() - ex, c.y() - ey, 0.0);
  b.box_max_world_m = Eigen::Vector3d(c.x() + ex, c.y() + ey, v.height_m);
  blockers_.push_back(b);
  return static_cast<int>(blockers_.size()) - 1;
}

void Scene::setVehicles(const std::vector<VehicleBox>& vehicles) {
  faces_.resize(static_cast<std::size_t>(num_static_faces_));
  blockers_.resize(static_cast<std::size_t>(num_static_blockers_));
  edges_.resize(static_cast<std::size_t>(num_static_edges_));
  has_ego_body_ = false;
  vehicle_ids_.resize(vehicles.size());
  for (std::size_t k = 0; k < vehicles.size(); ++k) {
    const VehicleBox& v = vehicles[k];
    vehicle_ids_[k] = v.id;
    const int vehicle = static_cast<int>(k);
    const int blocker = appendBoxBlocker(v, vehicle);
    const double half_l = 0.5 * v.length_m, half_w = 0.5 * v.width_m, h = v.height_m;
    const Eigen::Vector2d fwd(std::cos(v.heading_rad), std::sin(v.heading_rad));
    const Eigen::Vector2d left(-fwd.y(), fwd.x());
    const Eigen::Vector2d& c = v.center_world_m;
    const Eigen::Vector3d f3(fwd.x(), fwd.y(), 0.0), l3(left.x(), left.y(), 0.0);
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d c3(c.x(), c.y(), 0.0);
    addVehicleFace(vehicle, kVehicleFront, f3, c3 + half_l * f3 - half_w * l3, l3, v.width_m, z, h,
                   blocker);
    addVehicleFace(vehicle, kVehicleBack, -f3, c3 - half_l * f3 + half_w * l3, -l3, v.width_m, z, h,
                   blocker);
    addVehicleFace(vehicle, kVehicleRight, -l3, c3 - half_w * l3 - half_l * f3, f3, v.length_m, z,
                   h, blocker);
    addVehicleFace(vehicle, kVehicleLeft, l3, c3 + half_w * l3 + half_l * f3, -f3, v.length_m, z, h,
                   blocker);
    addVehicleFace(vehicle, kVehicleRoof, z, c3 - half_l * f3 - half_w * l3 + h * z, f3, v.length_m,
                   l3, v.width_m, blocker);
  }
}

void Scene::addEgoBody(const VehicleBox& body) {
  assert(!has_ego_body_);
  appendBoxBlocker(body, -1);
  has_ego_body_ = true;
}

bool Scene::faceContains(int face, const Eigen::Vector3d& p, double tolerance_m) const {
  const Face& f = faces_[static_cast<std::size_t>(face)];
  if (f.unbounded) return true;
  const Eigen::Vector3d q = p - f.origin_world_m;
  const double u = q.dot(f.axis_u_world), v = q.dot(f.axis_v_world);
  if (u < -tolerance_m || u > f.length_u_m + tolerance_m || v < -tolerance_m ||
      v > f.length_v_m + tolerance_m)
    return false;
  if (f.roof_of_building < 0) return true;
  // Polygonal roof: crossing-number test on the footprint.
  const std::vector<Eigen::Vector2d>& poly =
      buildings_[static_cast<std::size_t>(f.roof_of_building)].footprint_world_m;
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

namespace {

// Clips the parametric segment a + t d, t in [t0, t1], to blocker `b`; true if a piece of
// positive length remains inside.
bool clipToBlocker(const Blocker& b, const HalfPlane2* edges, const Eigen::Vector3d& a,
                   const Eigen::Vector3d& d, double t0, double t1) {
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = b.box_min_world_m[axis], hi = b.box_max_world_m[axis];
    if (d[axis] == 0.0) {
      if (a[axis] < lo || a[axis] > hi) return false;
      continue;
    }
    const double inv = 1.0 / d[axis];
    double ta = (lo - a[axis]) * inv, tb = (hi - a[axis]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t1 - t0 <= 1e-12) return false;
  }
  for (int e = 0; e < b.edge_count; ++e) {
    const HalfPlane2& h = edges[b.edge_begin + e];
    const double num = h.offset_m - (h.normal.x() * a.x() + h.normal.y() * a.y());
    const double den = h.normal.x() * d.x() + h.normal.y() * d.y();
    if (den == 0.0) {
      if (num < 0.0) return false;
      continue;
    }
    const double t = num / den;
    if (den > 0.0) {
      t1 = std::min(t1, t);
    } else {
      t0 = std::max(t0, t);
    }
    if (t1 - t0 <= 1e-12) return false;
  }
  return true;
}

}  // namespace

bool Scene::segmentHitsBlocker(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               int blocker) const {
  const Eigen::Vector3d d = b - a;
  return clipToBlocker(blockers_[static_cast<std::size_t>(blocker)], edges_.data(), a, d, 0.0, 1.0);
}

bool Scene::segmentBlocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int face_a,
                           int face_b) const {
  return segmentBlockedFrom(0, a, b, face_a, face_b);
}

bool Scene::segmentBlockedByVehicles(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int face_a,
                                     int face_b) const {
  return segmentBlockedFrom(num_static_blockers_, a, b, face_a, face_b);
}

bool Scene::segmentBlockedFrom(int first_blocker, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, int face_a, int face_b) const {
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  if (length <= 2.0 * kBlockedMarginM) return false;
  const double t0 = kBlockedMarginM / length, t1 = 1.0 - t0;
  int skip_a0 = 0, skip_a1 = 0, skip_b0 = 0, skip_b1 = 0;
  if (face_a >= 0) {
    skip_a0 = faces_[static_cast<std::size_t>(face_a)].blocker_begin;
    skip_a1 = faces_[static_cast<std::size_t>(face_a)].blocker_end;
  }
  if (face_b >= 0) {
    skip_b0 = faces_[static_cast<std::size_t>(face_b)].blocker_begin;
    skip_b1 = faces_[static_cast<std::size_t>(face_b)].blocker_end;
  }
  // The segment's bounding box: a blocker whose box it does not meet cannot hold a piece of it
  // (a cheap pre-test of clipToBlocker's slab test, same result).
  const Eigen::Vector3d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
  const int n = static_cast<int>(blockers_.size());
  for (int i = first_blocker; i < n; ++i) {
    const Blocker& blocker = blockers_[static_cast<std::size_t>(i)];
    if ((hi.x() < blocker.box_min_world_m.x()) | (lo.x() > blocker.box_max_world_m.x()) |
        (hi.y() < blocker.box_min_world_m.y()) | (lo.y() > blocker.box_max_world_m.y()) |
        (hi.z() < blocker.box_min_world_m.z()) | (lo.z() > blocker.box_max_world_m.z()))
      continue;
    if ((i >= skip_a0 && i < skip_a1) || (i >= skip_b0 && i < skip_b1)) continue;
    if (clipToBlocker(blocker, edges_.data(), a, d, t0, t1)) return true;
  }
  return false;
}

std::string Scene::faceLabel(int face) const {
  const Face& f = faces_[static_cast<std::size_t>(face)];
  switch (f.kind) {
    case SurfaceKind::kGround:
      return "ground";
    case SurfaceKind::kBuilding: {
      const Building& b = buildings_[static_cast<std::size_t>(f.owner)];
      if (f.roof_of_building >= 0) return b.id + "/roof";
      return b.id + "/wall" + std::to_string(f.local_index);
    }
    case SurfaceKind::kVehicle: {
      static constexpr std::array<const char*, kFacesPerVehicle> kNames{"front", "back", "right",
                                                                        "left", "roof"};
      return vehicle_ids_[static_cast<std::size_t>(f.owner)] + "/" +
             kNames[static_cast<std::size_t>(f.local_index)];
    }
    case SurfaceKind::kOther:
      break;
  }
  return "face" + std::to_string(face);
}

}  // namespace canyon::channel
