#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tracker/localization/FusedPoseModel.h"
#include "tracker/localization/LocalizationTypes.h"

// Fused model-based pose estimate from the paths of all four arrays (issue 18 item 3; not in
// the paper): position, heading and v_c t_off jointly, by robust nonlinear least squares on
// the geometric model of eqs. (geo_formu), (time_formu) (FusedPoseModel.h).
//
// Unknowns: p = [x, y, psi, b] and one scatter point s_l (3-D, world) per single-bounce path.
// Cost: (1/2) sum_l rho(||e_l(p, s_l)||^2), e_l the five whitened residuals of path l, rho a
// robust loss on the path's squared norm (Cauchy by default), minimised by Levenberg-Marquardt
// with the Schur complement over the scatter points (block-arrow normal equations; the robust
// weights rho'(.) re-evaluated every iteration, IRLS). After convergence a path whose
// ||e_l||^2 exceeds the chi-square quantile of its degrees of freedom (5 LOS, 2 single bounce)
// is removed, the worst first, and the problem re-solved. Covariance of p: the inverse of the
// Schur complement S = H_pp - sum_l H_ps,l H_ss,l^-1 H_sp,l of J^T J (unit-weight, whitened),
// i.e. the pose block with the scatter points marginalised.
namespace canyon::tracker {

enum class FusedLoss { kNone, kHuber, kCauchy };
const char* toString(FusedLoss loss);

struct FusedPoseOptions {
  /// Measurement standard deviations: delay 0.1 ns (times v_c), m; angles 0.1 deg, rad. > 0.
  FusedSigmas sigmas;
  FusedLoss loss = FusedLoss::kCauchy;
  /// Scale k of the loss on a path's whitened norm ||e_l|| (Huber: quadratic below k; Cauchy:
  /// rho(s) = k^2 log(1 + s / k^2)), > 0.
  double loss_scale = 3.0;
  int max_iterations = 50;           ///< LM iterations per solve, >= 1
  double initial_lambda = 1e-4;      ///< Marquardt damping (times diag(H)), > 0
  double function_tolerance = 1e-6;  ///< converged when |d cost| / cost below, > 0
  double step_tolerance = 1e-6;      ///< converged when ||dp|| below this (m / rad), > 0
  /// A path is LOS when its AoA (global with the start heading) is within this of the
  /// reversed AoD, rad, in (0, pi/2). One per array (the earliest); other LOS-like paths of
  /// the array are not used (their scatter point would be anywhere on the line).
  double los_angle_tolerance_rad = 5.0 * kPi / 180.0;
  bool reject_outliers = true;
  double outlier_probability = 0.999;  ///< chi-square quantile of the outlier test, (0, 1)
  int max_outlier_removals = 4;        ///< >= 0
  int min_paths = 2;                   ///< fewer usable paths: no estimate, >= 1
  /// Largest accepted sqrt(trace) of the position covariance, m, > 0 (inf: off).
  double max_position_sd_m = 5.0;
  /// Plausible region of the vehicle centre, the map's (as WlsOptions). Default: no gate.
  PlausibleRegion plausible_region;

  bool IsValid(std::string* why) const;
};

/// Where the solver starts: the previous estimate, or the WLS fix with a heading prior.
struct FusedStart {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  double c_t_off_m = 0.0;
};

/// Ceres-style account of a solve (the last one, after outlier removals).
struct FusedSummary {
  bool converged = false;
  int iterations = 0;         ///< LM iterations over all solves
  double initial_cost = 0.0;  ///< robust cost at the start of the first solve
  double final_cost = 0.0;    ///< robust cost at the end
  std::string reason;         ///< why it stopped / why there is no estimate
  int num_residuals = 0;
  int num_unknowns = 0;
};

struct FusedPathUse {
  int source_index = -1;  ///< index into the solve's input
  int array = 0;
  bool los = false;
  Eigen::Vector3d scatter_m = Eigen::Vector3d::Zero();  ///< single bounce only
  double chi2 = 0.0;                                    ///< ||e_l||^2 at the solution
};

struct FusedPoseEstimate {
  bool valid = false;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;  ///< wrapped to (-pi, pi]
  double c_t_off_m = 0.0;    ///< v_c t_off (paper sign), m
  /// Covariance of [x, y, psi, b] (scatter points marginalised), m / rad.
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Constant(std::numeric_limits<double>::quiet_NaN());
  double position_sd_m() const;  ///< sqrt(trace of the position block)
  FusedSummary summary;
  std::vector<FusedPathUse> used;
  std::vector<int> rejected;  ///< source indices removed by the outlier test
  std::vector<int> unused;    ///< source indices not used (invalid, LOS duplicates, no start)
};

class FusedPoseEstimator {
 public:
  /// Throws std::invalid_argument naming a bad option.
  explicit FusedPoseEstimator(LocalizationGeometry geometry = {}, FusedPoseOptions options = {});

  const FusedPoseOptions& options() const { return options_; }

  /// Estimates the pose from `paths` (all arrays), starting at `start`.
  FusedPoseEstimate solve(const std::vector<LocalizationPath>& paths,
                          const FusedStart& start) const;

 private:
  LocalizationGeometry geometry_;
  FusedPoseOptions options_;
};

}  // namespace canyon::tracker
