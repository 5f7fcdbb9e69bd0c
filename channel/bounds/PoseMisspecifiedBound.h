#pragma once

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/bounds/MisspecifiedBound.h"
#include "channel/radio/ArrayLayout.h"

// The misspecified bound of the pose (docs/crlb.md): the channel parameters eta of the
// pseudo-true paths that stand for a LOS or first-order true path are mapped to the pose
// through the geometry the WLS models (PoseFisher.h: g(p), p = [x, y, heading, b] and a
// scatterer per first-order path). A two-step estimator that fits
//   p_hat = argmin (eta_hat - g(p))^T W (eta_hat - g(p)),
// W the assumed model's Fisher information of eta (the other paths' parameters and the gains
// removed by a Schur complement: the weights of a receiver that believes its model), with
// eta_hat about eta0 = theta0 with covariance C = MCRB (per array), converges to
//   p0 = argmin (eta0 - g(p))^T W (eta0 - g(p))
// with covariance A_p^{-1} B_p A_p^{-1}, A_p = d^2/dp^2 of the half cost at p0 (central
// differences of the analytic gradient -T^T W r), B_p = T^T W C W T, and
//   LB_p = A_p^{-1} B_p A_p^{-1} + (p0 - p_bar)(p0 - p_bar)^T  (pose block, scatterers nuisance).
// Matched (theta0 = theta_bar, C = W^{-1}) this is the classic pose CRB of PoseFisher.
namespace canyon::bounds {

struct PoseMisspecifiedBound {
  bool valid = false;
  /// p0 - p_bar: [x_m, y_m, heading_rad, b_m] (b = c * clock error).
  Eigen::Vector4d p0 = Eigen::Vector4d::Constant(kNoBound);  ///< [x_m, y_m, heading_rad, b_m]
  Eigen::Vector4d bias = Eigen::Vector4d::Constant(kNoBound);
  Eigen::Matrix4d mcrb = Eigen::Matrix4d::Constant(kNoBound);  ///< about p0
  Eigen::Matrix4d lb = Eigen::Matrix4d::Constant(kNoBound);    ///< about p_bar
  double bias_position_m = kNoBound;  ///< |(p0 - p_bar)_xy|, the model limit of the position
  double mcrb_position_m = kNoBound;  ///< sqrt(tr of the xy block of the MCRB)
  double lb_position_m = kNoBound;    ///< sqrt(tr of the xy block of the LB)
  double mcrb_heading_rad = kNoBound, lb_heading_rad = kNoBound;
  int los_paths = 0, reflection_paths = 0;
  int iterations = 0;  ///< Gauss-Newton iterations to p0
};

/// `channels` per array (invalid ones are skipped), the true paths (their order and, for
/// first-order paths, the scatterer start), the true pose and clock error, and each array's
/// receive-window start on the receiver clock (the pseudo ToA is window start + delay).
PoseMisspecifiedBound poseMisspecifiedBound(
    const std::array<ArrayMisspecifiedBound, radio::kNumEgoArrays>& channels,
    const std::array<double, radio::kNumEgoArrays>& window_start_rx_s,
    const channel::PathSet& paths, const Eigen::Vector2d& center_m, double heading_rad,
    double clock_error_s, const radio::BsArray& bs, const radio::EgoArrayLayout& layout);

/// Per array, per pseudo-true path (index of ArrayMisspecifiedBound::pseudo_true) the channel
/// parameters observed in its place (an estimate assigned to it); none: not observed.
using AlternativePaths = std::array<std::vector<std::optional<LocalPath>>, radio::kNumEgoArrays>;

/// The pose [x_m, y_m, heading_rad, b_m] that the same two-step fit (the same paths, the same
/// W) maps other channel parameters to, e.g. F-MOMP's on mu_bar or on the noisy measurements:
/// the error budget's stages. None when nothing is observed or T^T W T is singular.
std::optional<Eigen::Vector4d> mappedPose(
    const std::array<ArrayMisspecifiedBound, radio::kNumEgoArrays>& channels,
    const AlternativePaths& alternatives,
    const std::array<double, radio::kNumEgoArrays>& window_start_rx_s,
    const channel::PathSet& paths, const Eigen::Vector2d& center_m, double heading_rad,
    double clock_error_s, const radio::BsArray& bs, const radio::EgoArrayLayout& layout);

}  // namespace canyon::bounds
