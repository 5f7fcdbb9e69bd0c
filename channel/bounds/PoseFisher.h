#pragma once

#include <array>
#include <optional>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/bounds/CrlbTypes.h"
#include "channel/bounds/FisherAlgebra.h"
#include "channel/radio/ArrayLayout.h"

// From the channel parameters' Fisher information to the pose's: J_pose = sum_a T_a^T J_a T_a,
// T_a the Jacobian of array a's path parameters with respect to the pose, in the geometry the
// WLS models (docs/localization.md, eqs. geo_formu, time_formu):
//   r_a = [r_v + R(heading) o_a; h_v],  pseudo ToA = (length + b) / c,  b = c * clock error,
//   LOS:          length = |r_a - r_B|, AoD along r_a - r_B, AoA along r_B - r_a,
//   first order:  length = |s - r_B| + |s - r_a|, AoD along s - r_B, AoA along s - r_a, with the
//                 scatterer s an unknown nuisance (3 per path, as the WLS's free d_l),
//   AoA local az = global az - heading - yaw_a, AoD local az = global az - boresight.
// Paths of higher order carry no pose information here (their parameters are nuisance, removed
// by a Schur complement). The clock b is shared by the four arrays and removed last.
namespace canyon::bounds {

using Vector5d = Eigen::Matrix<double, 5, 1>;

/// The state the paths depend on: vehicle centre, heading and b = c * clock error (m).
struct PoseState {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  double clock_m = 0.0;
};

/// [pseudo ToA (s), aoa_az_local, aoa_el, aod_az_local, aod_el] of a LOS path of `array`.
Vector5d losParameters(const PoseState& pose, int array, const radio::BsArray& bs,
                       const radio::EgoArrayLayout& layout);
/// The same for a first-order path through scatterer `scatterer_m`.
Vector5d reflectionParameters(const PoseState& pose, const Eigen::Vector3d& scatterer_m, int array,
                              const radio::BsArray& bs, const radio::EgoArrayLayout& layout);
/// d losParameters / d [x, y, heading, b].
Eigen::Matrix<double, 5, 4> losJacobian(const PoseState& pose, int array, const radio::BsArray& bs,
                                        const radio::EgoArrayLayout& layout);
/// d reflectionParameters / d [x, y, heading, b, s_x, s_y, s_z].
Eigen::Matrix<double, 5, 7> reflectionJacobian(const PoseState& pose,
                                               const Eigen::Vector3d& scatterer_m, int array,
                                               const radio::BsArray& bs,
                                               const radio::EgoArrayLayout& layout);

/// The scatterer of a single-bounce path on its AoD ray at the distance its length fixes:
/// d = (R^2 - |D|^2) / (2 (R - u . D)), D = r_a - r_B, R = c * delay (the UKF's construction).
/// None when that distance is not positive and shorter than R.
std::optional<Eigen::Vector3d> singleBounceScatterer(const channel::Path& path,
                                                     const Eigen::Vector3d& array_m,
                                                     const radio::BsArray& bs);

/// The pose bound from every array's channel information and its true paths (the Jacobians
/// are evaluated at the true pose; the true clock error does not enter them). `method` inverts
/// the informations (FisherAlgebra.h).
PoseBound poseBound(const std::array<ArrayChannelFisher, radio::kNumEgoArrays>& channels,
                    const channel::PathSet& paths, const Eigen::Vector2d& center_m,
                    double heading_rad, const radio::BsArray& bs,
                    const radio::EgoArrayLayout& layout,
                    FisherInverse method = FisherInverse::kCholesky);

}  // namespace canyon::bounds
