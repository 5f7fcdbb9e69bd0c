#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "channel/radio/ArrayLayout.h"

// The Cramer-Rao lower bounds of one step (docs/crlb.md): per path the channel parameters
// (delay in the receive window, local AoA and AoD), and the pose (centre x, y, heading) with the
// receiver clock error as nuisance. Standard deviations; NaN where no bound exists (a path that
// was not measured, a singular Fisher information).
namespace canyon::bounds {

inline constexpr double kNoBound = std::numeric_limits<double>::quiet_NaN();

/// Geometric channel parameters of one path, in the order of every Fisher matrix here.
enum PathParameter : int { kDelay = 0, kAoaAz, kAoaEl, kAodAz, kAodEl, kNumPathParameters };

/// Bound (standard deviation) of one path's parameters, its complex gain a nuisance.
struct PathBound {
  bool valid = false;
  double delay_s = kNoBound;
  double aoa_az_rad = kNoBound, aoa_el_rad = kNoBound;  ///< local to the ego array
  double aod_az_rad = kNoBound, aod_el_rad = kNoBound;  ///< local to the BS array
};

/// Fisher information of one array's measurements about its paths' geometric parameters.
struct ArrayChannelFisher {
  /// Indices (into the array's true paths) of the paths in `information`, in its block order.
  std::vector<int> paths;
  /// (5 P) x (5 P) equivalent Fisher information of [delay_s, aoa_az, aoa_el, aod_az, aod_el]
  /// per path (s and rad), the complex gains removed as nuisance (Schur complement). Empty when
  /// the array was not measured.
  Eigen::MatrixXd information;
  /// Per true path of the array (same index); invalid for paths left out.
  std::vector<PathBound> bounds;
  /// Noise-free energy of each true path in the whitened measurements over sigma^2.
  std::vector<double> energy_snr;
};

/// Bound of the pose from every array's paths, the clock error as nuisance.
struct PoseBound {
  bool valid = false;
  double x_m = kNoBound, y_m = kNoBound;
  double position_m = kNoBound;  ///< sqrt(var_x + var_y)
  double heading_rad = kNoBound;
  double clock_s = kNoBound;
  /// sqrt(var_x + var_y) when the heading is known (an orientation tracker outside the step).
  double position_known_heading_m = kNoBound;
  /// 4 x 4 Fisher information of [x_m, y_m, heading_rad, c * clock_error_s (m)].
  Eigen::Matrix4d information = Eigen::Matrix4d::Zero();
  int los_paths = 0;         ///< LOS paths used
  int reflection_paths = 0;  ///< first-order paths used (scatterer a nuisance)
};

/// Everything a step records: the pose bound and, per array, the bound of its reference path
/// (the LOS path when there is one, else the path with the most energy in the measurements).
struct StepBound {
  bool computed = false;
  PoseBound pose;
  std::array<PathBound, radio::kNumEgoArrays> reference_path{};
  std::array<std::int8_t, radio::kNumEgoArrays> reference_path_index{-1, -1, -1, -1};
  std::array<bool, radio::kNumEgoArrays> reference_path_los{};
};

}  // namespace canyon::bounds
