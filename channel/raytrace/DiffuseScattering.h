#pragma once

#include <complex>
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/raytrace/EffectiveRoughness.h"
#include "channel/raytrace/ElementPattern.h"
#include "channel/raytrace/Scene.h"

// Diffuse-scattering paths of the effective-roughness model (EffectiveRoughness.h): the
// scene's faces are cut into tiles, and every tile lit by the BS (directly, or after one
// specular bounce on a static face) and seen from an array gives one path BS -> [reflection]
// -> tile -> array, with the ER field of a tile of area dA:
//   |gain|^2 = (lambda / 4 pi)^2 dA I(theta_i, psi_R, psi_i) |R_spec|^2 G_bs G_rx / (r_i r_s)^2
// (I the ER intensity, r_i the unfolded length to the tile, r_s the tile -> array length,
// R_spec the bounce's Fresnel factor times sqrt(1 - S^2) for two-hop paths; polarisation is
// treated as incoherent: power only). Phase: exp(-j 2 pi (r_i + r_s) / lambda) times a draw
// seeded by the tile's identity (hash), so results do not depend on thread count or order.
//
// Acceleration. The BS and the buildings do not move: the static tiles, their BS-side
// visibility (front side, static blockage) and the two-hop illuminations are computed once at
// construction. Per step only the vehicles' tiles are rebuilt, and per array the tiles are
// culled by patch (bounding sphere, strongest possible gain, receiver in front), then by tile
// gain with the element pattern's peak, then exactly; blockage (the vehicles on the BS side, all
// blockers on the array side) is tested last, strongest candidate first, until max_paths are
// accepted.
namespace canyon::channel {

struct DiffuseSettings {
  double wavelength_m = 0.0;
  double tile_size_m = 1.0;    ///< target tile edge; a face of length l gets ceil(l / size) tiles
  bool two_hop = true;         ///< also BS -> specular bounce (static face) -> tile -> array
  bool tile_buildings = true;  ///< walls and roofs
  bool tile_ground = true;     ///< the ground inside the buildings' bounding box (+ margin)
  bool tile_vehicles = true;
  double ground_margin_m = 10.0;
  ScatteringParameters ground;
  ScatteringParameters vehicle;
  /// Buildings of concrete or brick, and of glass, without their own parameters in the scene.
  ScatteringParameters concrete = defaultScattering(MaterialId::kConcrete);
  ScatteringParameters glass = defaultScattering(MaterialId::kGlass);
  ElementPattern bs_pattern = ElementPattern::k3gpp38901;
  ElementPattern ego_pattern = ElementPattern::k3gpp38901;
  double min_power_linear = 0.0;  ///< paths with |gain|^2 below this are dropped
  int max_paths = 32;             ///< strongest diffuse paths kept per array
  std::uint64_t seed = 0x5eedd1ffu;
};

/// The ER parameters of a face: its building's (scene file), else the settings' concrete
/// (concrete, brick) or glass class, else its material's default; the ground's and vehicles'
/// from the settings.
ScatteringParameters faceScattering(const Scene& scene, const Face& face,
                                    const DiffuseSettings& settings);

class DiffuseScatterer {
 public:
  /// Fresnel coefficients of a face at an incidence cosine (for two-hop bounces).
  using FresnelOfFace = std::function<FresnelCoefficients(const Face& face, double cos_incidence)>;

  /// Tiles the static faces of `scene` (before any vehicles) and lights them from `bs`.
  DiffuseScatterer(const Scene& scene, const radio::BsArray& bs, DiffuseSettings settings,
                   const FresnelOfFace& fresnel);

  /// Tiles the vehicles of the scene's current dynamic part (after Scene::setVehicles).
  void beginStep(const Scene& scene);

  /// Appends the diffuse paths of one array (at most max_paths, strongest first).
  void addPaths(const Scene& scene, int array, const Eigen::Vector3d& rx_world_m,
                double rx_boresight_az_rad, std::vector<Path>* out);

  int numStaticTiles() const { return num_static_tiles_; }
  int numStaticIlluminations() const { return static_cast<int>(static_.size()); }
  int numVehicleIlluminations() const { return static_cast<int>(dynamic_.size()); }

 private:
  // One tile lit by one source (the BS, or the BS's image in a static face).
  struct Illumination {
    Eigen::Vector3d centre_m;
    Eigen::Vector3d normal;
    Eigen::Vector3d specular_dir;    // the incident direction mirrored in the tile's plane
    Eigen::Vector3d back_dir;        // from the tile back toward the (image) source
    Eigen::Vector3d first_point_m;   // where the path leaves the BS toward: bounce or tile
    Eigen::Vector3d bounce_m;        // two-hop: the specular point
    double amplitude = 0.0;          // lambda/(4 pi) sqrt(dA S^2 cos/F G_bs) |R| / r_i
    double incident_length_m = 0.0;  // r_i, unfolded
    double phase_rad = 0.0;          // the tile's seeded draw
    double lambda = 1.0;
    int alpha_r = 0, alpha_i = 0;
    int face = -1;         // the tile's face
    int bounce_face = -1;  // two-hop: the specular face, else -1
  };
  // A run of illuminations of one face and source, with a bounding sphere.
  struct Patch {
    Eigen::Vector3d centre_m;
    double radius_m = 0.0;
    double max_amplitude = 0.0;
    double min_incident_m = 0.0;  // smallest r_i
    Eigen::Vector3d normal;
    double offset = 0.0;
    Eigen::Vector3d specular_dir;  // of its first illumination
    Eigen::Vector3d back_dir;
    double lambda = 1.0;
    int alpha_r = 0, alpha_i = 0;
    int begin = 0, end = 0;
  };
  // A patch (or an accepted path) with an upper bound of (or its exact) power.
  struct Candidate {
    double power;
    int index;  // patch: into static_patches_ (>= 0) or dynamic_patches_ (-1 - i);
                // accepted: into static_ (>= 0) or dynamic_ (-1 - i)
  };
  // An entry of the best-first search: a block of patches or a patch, with its bound.
  struct HeapItem {
    double bound;
    int key;  // index * 4 + dynamic * 2 + is_block
  };
  struct ArrayScratch {
    std::vector<HeapItem> heap;
    std::vector<Candidate> accepted;  // sorted by decreasing power, at most max_paths
  };

  void tileFace(const Scene& scene, int face, std::vector<Eigen::Vector3d>* centres,
                std::vector<double>* areas, std::vector<std::uint64_t>* ids) const;
  bool illuminate(const Scene& scene, int face, const Eigen::Vector3d& centre, double area,
                  std::uint64_t tile_id, const Eigen::Vector3d& source, double source_amplitude,
                  int bounce_face, const Eigen::Vector3d& bounce, Illumination* out) const;
  // Patches of kPatchTiles^2 illuminations of the run [begin, end), and blocks of up to
  // kPatchesPerBlock of those patches (a two-level hierarchy of bounding spheres).
  void appendPatches(const std::vector<Illumination>& ills, int begin, int end,
                     std::vector<Patch>* patches, std::vector<Patch>* blocks) const;
  // Upper bound of the power any illumination of the patch delivers at rx (0: none).
  // Below `cut` it may return any value below `cut` (the pattern is then not evaluated).
  double patchBound(const Patch& patch, const Eigen::Vector3d& rx, double rx_boresight_az_rad,
                    double cut) const;
  // Tests the illuminations of one patch, inserting the unblocked ones among the strongest.
  void scanPatch(const Scene& scene, const Patch& patch, bool dynamic, const Eigen::Vector3d& rx,
                 double rx_boresight_az_rad, ArrayScratch* scratch) const;
  bool blocked(const Scene& scene, const Illumination& ill, bool dynamic,
               const Eigen::Vector3d& rx) const;

  const radio::BsArray bs_;
  const DiffuseSettings settings_;
  double bs_gain_max_ = 1.0, rx_gain_max_ = 1.0;
  int num_static_tiles_ = 0;
  std::vector<Illumination> static_;
  std::vector<Patch> static_patches_;
  std::vector<Patch> static_blocks_;
  std::vector<Illumination> dynamic_;
  std::vector<Patch> dynamic_patches_;
  std::vector<Patch> dynamic_blocks_;
  // Scratch: per step (beginStep), and per array (addPaths of different arrays may run
  // concurrently).
  std::vector<Eigen::Vector3d> tile_centres_;
  std::vector<double> tile_areas_;
  std::vector<std::uint64_t> tile_ids_;
  std::array<ArrayScratch, radio::kNumEgoArrays> scratch_;
};

}  // namespace canyon::channel
