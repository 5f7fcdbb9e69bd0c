#pragma once

#include <Eigen/Core>

#include "tracker/localization/LocalizationTypes.h"

// The geometric measurement model of one LOS or first-order single-bounce path (Sec. III-C,
// eqs. (geo_formu), (time_formu)) as the fused pose estimate (FusedPose.h) uses it.
//
// Pose p = [x, y, psi, b]: vehicle centre, heading (rad, CCW from +x) and b = v_c t_off (m).
// Array position r_a = [r_v + R(psi) o_a; h_v]. A single-bounce path has its scatter point
// s (world, m); a LOS path has none. With g_d the direction leaving the BS and g_a the one
// leaving the array,
//     LOS:   g_d = r_a - r_B,  g_a = r_B - r_a,  length = |r_a - r_B|,
//     NLOS:  g_d = s - r_B,    g_a = s - r_a,    length = |s - r_B| + |r_a - s|,
// the five whitened residuals are
//     e = [ (length - (v_c delay_rx + b)) / sd_range,                         (time_formu)
//           wrap(az(g_d) - boresight_B - aod_az) / sd_aod,  (el(g_d) - aod_el) / sd_aod,
//           wrap(az(g_a) - psi - yaw_a - aoa_az) / sd_aoa,  (el(g_a) - aoa_el) / sd_aoa ],
// az = atan2(g_y, g_x), el = atan2(g_z, |g_xy|) (= asin(g_z / |g|)).
namespace canyon::tracker {

using FusedPoseVector = Eigen::Vector4d;  ///< [x_m, y_m, heading_rad, c_t_off_m]
using FusedResidual = Eigen::Matrix<double, 5, 1>;
using FusedPoseJacobian = Eigen::Matrix<double, 5, 4>;
using FusedScatterJacobian = Eigen::Matrix<double, 5, 3>;

/// One path's measurement in the form the model uses.
struct FusedPathMeasurement {
  int array = 0;                     ///< EgoArrayLayout index
  bool los = false;                  ///< no scatter point
  double pseudo_range_m = 0.0;       ///< v_c delay_rx (offset carried), m
  radio::Direction aoa_array_local;  ///< at the ego array, rad
  radio::Direction aod_bs_local;     ///< at the BS, rad
};

/// Measurement standard deviations the residuals are divided by. Defaults: delay 0.1 ns (times
/// v_c); angles 0.1 deg, F-MOMP's matched-path errors (p50 0.07-0.09 deg, p80 0.12-0.21 deg on
/// the default run); 0.5 deg made the outlier test too lax on ds1 (docs/localization.md).
struct FusedSigmas {
  double range_m = 0.1e-9 * kSpeedOfLight_mps;
  double aoa_rad = 0.1 * kPi / 180.0;
  double aod_rad = 0.1 * kPi / 180.0;
};

/// Whitened residual e of `m` at pose `pose` and scatter point `scatter_m` (unused for LOS),
/// and its Jacobians de/dpose, de/dscatter (zero for LOS) when the pointers are not null.
FusedResidual fusedPathResidual(const LocalizationGeometry& geometry, const FusedSigmas& sigmas,
                                const FusedPathMeasurement& m, const FusedPoseVector& pose,
                                const Eigen::Vector3d& scatter_m,
                                FusedPoseJacobian* d_pose = nullptr,
                                FusedScatterJacobian* d_scatter = nullptr);

/// World position of array `array` for the pose, and d r_a / d pose (3 x 4) when not null.
Eigen::Vector3d fusedArrayPosition(const LocalizationGeometry& geometry, int array,
                                   const FusedPoseVector& pose,
                                   Eigen::Matrix<double, 3, 4>* d_pose = nullptr);

}  // namespace canyon::tracker
