#pragma once

#include <array>
#include <complex>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/PathSource.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/raytrace/DiffuseScattering.h"
#include "channel/raytrace/EdgeDiffraction.h"
#include "channel/raytrace/EffectiveRoughness.h"
#include "channel/raytrace/ElementPattern.h"
#include "channel/raytrace/Material.h"
#include "channel/raytrace/Scene.h"

// Image-method ray tracer: LOS and specular reflections of order 1..max_order off building
// faces, the ground and the other vehicles' faces, from the BS array to each of the ego's roof
// arrays, every segment tested for blockage (docs/ray_tracer.md).
//
// Per step: the vehicles of the snapshot replace the scene's dynamic part; the tree of BS
// images (one node per face sequence that survives facing and beam pruning) is built once and
// shared by the 4 arrays; each array then back-tracks every node (reflection points inside the
// finite faces, both ends of each bounce on the face's front side), tests the segments for
// blockage and computes the path's gain. Buffers are held by the tracer and reused, so a step
// does not allocate once they have grown; arrays run in parallel (OpenMP) with results
// independent of the thread count.
//
// Per path: gain = lambda / (4 pi L) * P * sqrt(G_bs G_ego) * exp(-j 2 pi L / lambda), delay =
// L / c, L the unfolded length. Polarisation model: vertical at both ends, carried as a field
// vector: at the BS e = e_z projected orthogonal to the first segment; at each bounce e is split
// into TE (along k x n) and TM (in the plane of incidence) parts, scaled by the Fresnel
// coefficients of the face's material at the bounce's incidence angle (Material.h convention);
// at the array P = e . e_rx, e_rx the vertical polarisation orthogonal to the last segment. So
// P = Gamma_TE for a horizontal path off a vertical wall, Gamma_TM (the two-ray "vertical"
// coefficient) off the ground, 1 for LOS, and the model is reciprocal.
//
// Options diffuse and diffraction (off by default) add, per array, the diffuse-scattering paths
// of DiffuseScatterer (and scale every specular bounce by sqrt(1 - S^2)) and the UTD paths of
// EdgeDiffractor, merged into the array's list before the sort.
namespace canyon::channel {

struct ImageMethodTracerOptions {
  /// Carrier frequency, Hz; > 0 and inside ITU-R P.2040-3 Table 3's range of every material
  /// used (unless extrapolate_materials).
  double carrier_hz = 73e9;
  /// Most reflections per path, 0 (LOS only) .. 3 (kMaxReflectionOrder).
  int max_order = 2;
  bool reflect_off_buildings = true;  ///< building walls and roofs are reflectors
  bool reflect_off_ground = true;     ///< the ground plane z = 0 is a reflector
  bool reflect_off_vehicles = true;   ///< the other vehicles' sides and roofs are reflectors
  /// Element pattern at the BS (boresight BsArray::boresight_az_world_rad, horizontal).
  ElementPattern bs_pattern = ElementPattern::k3gpp38901;
  /// Element pattern at each ego array (boresight: vehicle heading + the array's yaw).
  ElementPattern ego_pattern = ElementPattern::k3gpp38901;
  /// Material of the ground plane. Concrete by default: Table 3 gives the ground classes
  /// (very_dry/medium_dry/wet_ground) for 1-10 GHz only, so at 73 GHz they need
  /// extrapolate_materials = true.
  MaterialId ground_material = MaterialId::kConcrete;
  MaterialId vehicle_material = MaterialId::kMetal;  ///< vehicle bodies
  /// Evaluate Table 3's power laws outside their stated frequency range instead of refusing.
  bool extrapolate_materials = false;
  /// Paths with 20 log10 |gain| below this are dropped, dB (gain includes the element
  /// patterns); -infinity keeps every path.
  double min_path_gain_db = -std::numeric_limits<double>::infinity();
  /// OpenMP threads for the image tree and across the 4 arrays; 1 = serial (default: a step
  /// takes well under 1 ms serially, and sweeps run many processes side by side), 0 = the
  /// OpenMP default (OMP_NUM_THREADS). >= 0. Results do not depend on it.
  int num_threads = 1;

  // Diffuse scattering, effective-roughness model (DiffuseScattering.h); off by default.
  /// Adds BS -> tile -> array paths (and BS -> specular bounce -> tile -> array), and scales
  /// every specular reflection by sqrt(1 - S^2) of its face.
  bool diffuse = false;
  /// Tile edge, m, [0.05, 20]: 1.5 m, fitted on the authors' ds1 (docs/ray_tracer.md, "Tile
  /// size", "Comparison with the authors' channels").
  double tile_size_m = 1.5;
  /// Also the two-hop diffuse paths BS -> specular bounce on a static face -> tile -> array.
  bool diffuse_two_hop = true;
  /// Diffuse paths with 20 log10 |gain| below this are dropped, dB, finite, < 0.
  double diffuse_min_gain_db = -150.0;
  /// Strongest diffuse paths kept per array, [1, 4096].
  int diffuse_max_paths = 32;
  /// ER parameters of the ground, the vehicles, and the buildings of concrete or brick and of
  /// glass (a polygon's own scattering_* parameters in the scene file win; other building
  /// materials keep defaultScattering).
  ScatteringParameters ground_scattering = defaultScattering(MaterialId::kConcrete);
  ScatteringParameters vehicle_scattering = defaultScattering(MaterialId::kMetal);
  ScatteringParameters concrete_scattering = defaultScattering(MaterialId::kConcrete);
  ScatteringParameters glass_scattering = defaultScattering(MaterialId::kGlass);

  // Edge diffraction, UTD (EdgeDiffraction.h); off by default.
  /// Adds BS -> edge -> array paths at the buildings' and vehicles' convex edges.
  bool diffraction = false;
  /// Diffracted paths with 20 log10 |gain| below this are dropped, dB, finite, < 0.
  double diffraction_min_gain_db = -150.0;
  /// Strongest diffracted paths kept per array, [1, 4096].
  int diffraction_max_paths = 16;

  // The ego's own body (docs/ray_tracer.md, "The ego's body"); off by default.
  /// The ego is a box (ego_length_m x ego_width_m x ego_height_m, centred on the vehicle's
  /// centre, standing on the ground) that blocks every segment of every path through it, as
  /// the other vehicles do; it has no reflecting faces and no diffracting edges of its own (its
  /// arrays sit on its outline). The arrays must lie on or outside it.
  bool ego_body = false;
  double ego_length_m = 5.0;  ///< (0, 30] m; 3GPP TR 37.885 passenger car: 5 x 2 x 1.6 m
  double ego_width_m = 2.0;   ///< (0, 5] m
  double ego_height_m = 1.6;  ///< (0, 5] m

  /// Whether every field is in range; otherwise names the field and its range in `why`.
  bool IsValid(std::string* why) const;
  /// IsValid, and every material of `scene` (buildings) is valid at the carrier.
  bool IsValidFor(const Scene& scene, std::string* why) const;
};

/// Counters of the last traced step (for benchmarks and docs).
struct TraceStats {
  int faces = 0;  ///< active reflecting faces (static + vehicles)
  std::array<int, kMaxReflectionOrder + 1> image_nodes{};  ///< BS images per order (0: BS)
  /// Paths found per array and order.
  std::array<std::array<int, kMaxReflectionOrder + 1>, radio::kNumEgoArrays> paths{};
  /// Image nodes back-tracked per array (those passing the last-bounce prefilter).
  std::array<int, radio::kNumEgoArrays> backtracked{};
};

class ImageMethodTracer final : public PathSource {
 public:
  /// Throws std::invalid_argument with the reason if !options.IsValidFor(scene) (a
  /// configuration error; check IsValidFor first for a friendlier message).
  ImageMethodTracer(Scene scene, radio::BsArray bs, radio::EgoArrayLayout layout,
                    ImageMethodTracerOptions options = {});

  /// Traces BS -> each ego array for the snapshot's ego pose and vehicles. Paths of each
  /// array are sorted by decreasing power. Reuse `out` across steps to avoid allocation.
  void paths(const TrafficSnapshot& snapshot, PathSet* out) override;

  const Scene& scene() const { return scene_; }
  const radio::BsArray& bs() const { return bs_; }
  const radio::EgoArrayLayout& layout() const { return layout_; }
  const ImageMethodTracerOptions& options() const { return options_; }
  const TraceStats& lastStats() const { return stats_; }
  /// The diffuse scatterer (null unless options.diffuse).
  const DiffuseScatterer* diffuseScatterer() const { return diffuse_.get(); }
  double wavelength_m() const { return wavelength_m_; }

 private:
  struct Plane {  // inside: normal . x + offset >= 0
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    double offset = 0.0;
  };
  // One image of the BS: the face sequence from the root to this node.
  struct ImageNode {
    Eigen::Vector3d image_world_m = Eigen::Vector3d::Zero();
    int face = -1;    // last face; -1: the BS itself (the LOS)
    int parent = -1;  // node index
    int order = 0;
    int plane_begin = 0;  // beam planes [plane_begin, plane_begin + plane_count)
    int plane_count = 0;
  };
  // Active faces and their objects (runs of faces of one building, vehicle or the ground) as
  // structures of arrays, for the vectorisable culling passes.
  struct FaceTable {
    std::vector<double> nx, ny, nz, offset;
    std::vector<double> cx, cy, cz, radius;  // bounding sphere of the face
    std::vector<int> face, leaf_ok;
    void clear();
  };
  struct GroupTable {
    std::vector<double> cx, cy, cz, radius;  // bounding sphere of the object
    std::vector<int> begin, end;             // its faces in the FaceTable
    void clear();
  };
  // Plane and rectangle of every scene face, for the per-array last-bounce prefilter.
  struct FaceRect {
    double nx, ny, nz, offset, ox, oy, oz, ux, uy, uz, vx, vy, vz, lu, lv;
  };
  // Children of a contiguous range of parents, built by one thread; merged in order.
  struct TreeChunk {
    std::vector<ImageNode> nodes;
    std::vector<Plane> planes;
    std::vector<double> group_clear;
    std::vector<int> group_candidates;
  };
  // Per-array scratch, owned by the tracer (not per thread) so results do not depend on the
  // thread count.
  struct ArrayScratch {
    std::array<Eigen::Vector3d, kMaxReflectionOrder> points{};
    std::array<int, kMaxReflectionOrder> faces{};
    std::vector<int> candidates;  // nodes that passed the last-bounce prefilter
  };

  int threadCount() const;
  void collectFaces();
  void buildImageTree(int threads);
  void expandParents(std::size_t parent_begin, std::size_t parent_end, int order,
                     TreeChunk* out) const;
  bool beamTouchesFace(const ImageNode& parent, int table_index, const Face& face) const;
  static bool sphereInLeafBeam(const Eigen::Vector3d& image, const Face& face,
                               const Eigen::Vector3d& centre, double radius);
  void traceArray(int array, const Eigen::Vector3d& rx_world_m, double rx_boresight_az_rad,
                  std::vector<Path>* out);
  bool tracePath(const ImageNode& leaf, const Eigen::Vector3d& rx_world_m,
                 double rx_boresight_az_rad, ArrayScratch* scratch, Path* path) const;
  std::complex<double> faceEta(const Face& face) const;
  // sqrt(1 - S^2) of the face with diffuse on, else 1.
  double roughnessFactor(const Face& face, int face_index) const;

  Scene scene_;
  radio::BsArray bs_;
  radio::EgoArrayLayout layout_;
  ImageMethodTracerOptions options_;
  double wavelength_m_ = 0.0;
  double min_power_linear_ = 0.0;
  std::array<std::complex<double>, kNumMaterials> eta_by_material_{};
  std::complex<double> ground_eta_{};
  std::complex<double> vehicle_eta_{};
  std::vector<double> static_roughness_;  // sqrt(1 - S^2) per static face (diffuse on)
  double vehicle_roughness_ = 1.0;
  std::unique_ptr<DiffuseScatterer> diffuse_;
  std::unique_ptr<EdgeDiffractor> diffractor_;

  // Per step.
  Eigen::Vector3d rx_centre_world_m_ = Eigen::Vector3d::Zero();  // sphere around the arrays
  double rx_radius_m_ = 0.0;
  FaceTable faces_;
  GroupTable groups_;
  std::vector<FaceRect> rects_;  // indexed by scene face
  std::vector<ImageNode> nodes_;
  std::vector<Plane> planes_;
  std::vector<TreeChunk> chunks_;
  std::array<ArrayScratch, radio::kNumEgoArrays> scratch_{};
  TraceStats stats_;
};

}  // namespace canyon::channel
