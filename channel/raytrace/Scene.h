#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/TrafficSnapshot.h"
#include "channel/raytrace/EffectiveRoughness.h"
#include "channel/raytrace/Material.h"

// The geometry the ray tracer sees: a static part (the ground plane z = 0 and the buildings,
// footprints extruded to prisms) and a dynamic part replaced every step (the other vehicles as
// oriented boxes). Reflectors are planar faces, blockers are convex prisms standing on the
// ground; both are kept in flat arrays whose storage is reused from step to step.
namespace canyon::channel {

/// A building: its footprint extruded from z = 0 to height_m.
struct Building {
  std::string id;
  /// Simple polygon in the ground plane, either winding (stored counter-clockwise by
  /// Scene::addBuilding), without the closing repeat of the first vertex.
  std::vector<Eigen::Vector2d> footprint_world_m;
  double height_m = 10.0;
  MaterialId material = MaterialId::kConcrete;
  /// Diffuse-scattering parameters of its walls and roof (scene file params scattering_*);
  /// empty: defaultScattering(material).
  std::optional<ScatteringParameters> scattering;
};

/// A planar reflector. Rectangles (building walls, vehicle sides and roofs) are exactly
/// origin + [0, length_u] axis_u + [0, length_v] axis_v. A building roof is its footprint
/// polygon at z = height (its rectangle is the footprint's bounding box, used for pruning
/// only). The ground is the unbounded plane z = 0.
struct Face {
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();  ///< unit, toward the front (outside)
  double plane_offset_m = 0.0;  ///< the plane is { x : normal . x = plane_offset_m }
  Eigen::Vector3d origin_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_u_world = Eigen::Vector3d::UnitX();  ///< unit
  Eigen::Vector3d axis_v_world = Eigen::Vector3d::UnitY();  ///< unit, orthogonal to axis_u
  double length_u_m = 0.0;
  double length_v_m = 0.0;
  /// Corners of the rectangle, in order around it (for beam pruning).
  std::array<Eigen::Vector3d, 4> corners_world_m{};
  SurfaceKind kind = SurfaceKind::kOther;
  MaterialId material = MaterialId::kConcrete;
  bool unbounded = false;     ///< the ground plane
  int owner = -1;             ///< building index, vehicle index (last setVehicles), -1: ground
  int roof_of_building = -1;  ///< building index if this is that building's polygonal roof
  int local_index = 0;        ///< wall i = footprint edge i -> i+1; vehicle: kVehicleFace*
  /// Blockers [blocker_begin, blocker_end) are not tested for a segment that starts or ends on
  /// this face: the convex piece the face bounds (a segment leaving a face toward its front
  /// cannot re-enter that piece).
  int blocker_begin = 0;
  int blocker_end = 0;
};

/// Local face numbers of a vehicle box (Face::local_index).
enum VehicleFace : int {
  kVehicleFront = 0,
  kVehicleBack = 1,
  kVehicleRight = 2,
  kVehicleLeft = 3,
  kVehicleRoof = 4
};
inline constexpr int kFacesPerVehicle = 5;

/// Outward half-plane of a blocker's footprint edge: a ground point p is inside the footprint
/// when normal . p <= offset_m for every edge.
struct HalfPlane2 {
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
  double offset_m = 0.0;
};

/// A convex prism from z = 0 to box_max.z(): a convex piece of a building or a vehicle box.
struct Blocker {
  Eigen::Vector3d box_min_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_max_world_m = Eigen::Vector3d::Zero();
  int edge_begin = 0;  ///< into Scene::blockerEdges()
  int edge_count = 0;
  SurfaceKind kind = SurfaceKind::kBuilding;
  int owner = -1;  ///< building or vehicle index
};

class Scene {
 public:
  /// The ground plane only (face 0).
  Scene();

  /// Checks a footprint: at least 3 distinct finite vertices (a closing repeat of the first
  /// vertex and repeated consecutive vertices are dropped into `cleaned`), non-zero area,
  /// no self-intersection. Returns false and says why otherwise.
  static bool checkFootprint(const std::vector<Eigen::Vector2d>& footprint_world_m,
                             std::vector<Eigen::Vector2d>* cleaned, std::string* why);

  /// Adds a building (a programmer error unless checkFootprint passes and height > 0). Call
  /// before the first setVehicles. Returns its index.
  int addBuilding(Building building);

  /// Replaces the dynamic part: every vehicle of `vehicles` becomes a metal box (4 sides and a
  /// roof as reflectors, the box as a blocker). Reuses storage: no allocation once the
  /// capacity for this many vehicles has been reached (ids longer than the small-string
  /// buffer may allocate when they change).
  void setVehicles(const std::vector<VehicleBox>& vehicles);

  /// Adds the ego's own body after setVehicles (which removes it again): the box `body` as a
  /// blocker only, with no reflecting faces and no edges (docs/ray_tracer.md, "The ego's
  /// body"). Its blocker is the last one; segmentBlocked and segmentBlockedByVehicles test it.
  void addEgoBody(const VehicleBox& body);
  bool hasEgoBody() const { return has_ego_body_; }

  const std::vector<Building>& buildings() const { return buildings_; }
  const std::vector<Face>& faces() const { return faces_; }
  const std::vector<Blocker>& blockers() const { return blockers_; }
  const std::vector<HalfPlane2>& blockerEdges() const { return edges_; }
  int groundFace() const { return 0; }
  int numStaticFaces() const { return num_static_faces_; }
  int numStaticBlockers() const { return num_static_blockers_; }
  int numVehicles() const { return static_cast<int>(vehicle_ids_.size()); }
  const std::string& vehicleId(int vehicle) const { return vehicle_ids_[vehicle]; }

  /// Whether point `p_world_m`, assumed on the face's plane, lies inside the finite face
  /// (boundary included within `tolerance_m`).
  bool faceContains(int face, const Eigen::Vector3d& p_world_m, double tolerance_m) const;

  /// Whether the open segment a -> b passes through the inside of any blocker, except the
  /// blockers of faces `face_a` and `face_b` (the faces the segment starts and ends on, or -1).
  /// The last kBlockedMarginM of each end are not tested (the end points lie on faces).
  bool segmentBlocked(const Eigen::Vector3d& a_world_m, const Eigen::Vector3d& b_world_m,
                      int face_a, int face_b) const;

  /// segmentBlocked against the vehicles' blockers only (the dynamic part).
  bool segmentBlockedByVehicles(const Eigen::Vector3d& a_world_m, const Eigen::Vector3d& b_world_m,
                                int face_a, int face_b) const;

  /// Whether the segment passes through the inside of blocker `blocker` (no exclusions).
  bool segmentHitsBlocker(const Eigen::Vector3d& a_world_m, const Eigen::Vector3d& b_world_m,
                          int blocker) const;

  /// "ground", "south_2/wall1", "south_2/roof", "veh7/front", ...
  std::string faceLabel(int face) const;

  static constexpr double kBlockedMarginM = 1e-6;

 private:
  void addVehicleFace(int vehicle, int local_index, const Eigen::Vector3d& normal,
                      const Eigen::Vector3d& origin, const Eigen::Vector3d& axis_u, double length_u,
                      const Eigen::Vector3d& axis_v, double length_v, int blocker);
  static void finishFace(Face* face);
  /// Appends the box's blocker (and its 4 edge half-planes); returns its index.
  int appendBoxBlocker(const VehicleBox& box, int owner);
  bool segmentBlockedFrom(int first_blocker, const Eigen::Vector3d& a_world_m,
                          const Eigen::Vector3d& b_world_m, int face_a, int face_b) const;

  std::vector<Building> buildings_;
  std::vector<Face> faces_;
  std::vector<Blocker> blockers_;
  std::vector<HalfPlane2> edges_;
  std::vector<std::string> vehicle_ids_;
  int num_static_faces_ = 1;
  int num_static_blockers_ = 0;
  int num_static_edges_ = 0;
  bool has_ego_body_ = false;
};

}  // namespace canyon::channel
