#pragma once

#include <array>
#include <complex>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "channel/radio/ArrayLayout.h"

// One propagation path from the BS array to one ego array: the channel's ground truth.
namespace canyon::channel {

enum class SurfaceKind : std::uint8_t { kBuilding, kGround, kVehicle, kOther };

/// How a path interacts with a surface. Files written before the kinds existed (and imported
/// paths) read as reflections.
enum class InteractionKind : std::uint8_t {
  kReflection = 0,   ///< specular reflection (image method)
  kDiffraction = 1,  ///< edge diffraction (UTD, the point on the edge)
  kDiffuse = 2,      ///< diffuse scattering off a tile (effective roughness, the tile centre)
};

/// One interaction of a path, in travel order from the BS.
struct Interaction {
  Eigen::Vector3d point_world_m = Eigen::Vector3d::Zero();
  SurfaceKind kind = SurfaceKind::kOther;
  InteractionKind mechanism = InteractionKind::kReflection;
  /// Index of the face in the scene (or -1 when unknown, e.g. imported). A diffracting edge
  /// names one of its two faces (EdgeDiffraction.h).
  int surface_id = -1;
};

inline constexpr int kMaxReflectionOrder = 3;

struct Path {
  /// Complex baseband amplitude: |gain|^2 = received / transmitted power, element patterns at
  /// both ends included, array factors excluded (the radio applies the steering vectors).
  std::complex<double> gain{0.0, 0.0};
  double delay_s = 0.0;  ///< absolute time of flight (no clock offset)
  // Directions in the global frame, each pointing away from its own array along the path:
  // az = atan2(dy, dx), el = asin(dz / |d|).
  double aod_az_rad = 0.0;
  double aod_el_rad = 0.0;
  double aoa_az_rad = 0.0;
  double aoa_el_rad = 0.0;
  int order = 0;  ///< number of interactions (of any kind), 0 = LOS
  std::array<Interaction, kMaxReflectionOrder> interactions{};  ///< first `order` are valid
};

/// Paths of every ego array at one step, indexed as EgoArrayLayout::arrays.
using PathSet = std::array<std::vector<Path>, radio::kNumEgoArrays>;

}  // namespace canyon::channel
