#pragma once

#include <limits>
#include <string>

#include <Eigen/Core>

// EKF baseline of Sec. IV-C: state s = [x, y, v, varpi] (vehicle centre, speed, heading), the
// paper's state vector. The paper names only the state; docs/localization.md ("EKF baseline")
// says what is taken for the rest and why.
//
// Motion model: the paper's vehicle kinematics (Sec. II, r' = r + dt [v cos varpi, v sin varpi],
// varpi' = varpi + omega dt) with constant speed, over a step dt with a piecewise-constant
// longitudinal acceleration a ~ N(0, accel_sd^2) and yaw rate w:
//     x' = x + v cos(varpi) dt,   y' = y + v sin(varpi) dt,   v' = v,   varpi' = varpi + w_g dt,
//     plus G [a; w] with  G = [ dt^2/2 cos, -v dt^2/2 sin ;  dt^2/2 sin, v dt^2/2 cos ;
//                               dt, 0 ;  0, dt ],
// so Q = G diag(accel_sd^2, sigma_w^2) G^T. w_g is the gyroscope's yaw rate when the vehicle has
// one (sigma_w = gyro_sd), else 0 (sigma_w = yaw_rate_sd).
// Measurements, each a linear update:
//   the single-shot WLS fix z = [x, y] + n, n ~ N(0, R) with R the fix's own covariance
//       (WlsFix::position_covariance_unit times fix_row_sd^2), else fix_sd^2 I_2;
//   VO-ChAT's heading z = varpi + n, n ~ N(0, heading_sd^2) (the paper's orientation estimate);
//   the odometer's speed z = v + n (the onboard sensor the UKF baseline also gets).
// Gating: a fix whose NIS nu^T S^{-1} nu exceeds the chi-square(2) quantile of gate_probability
// is rejected (the WLS occasionally returns a fix metres off when a higher-order path slips
// through); after max_consecutive_rejections rejected fixes in a row the filter re-centres on the
// next fix (the track would otherwise stay locked out after a real jump).
namespace canyon::tracker {

using EkfState = Eigen::Matrix<double, 4, 1>;
using EkfCovariance = Eigen::Matrix<double, 4, 4>;

/// The motion model s' = f(s, dt; a, w) to first order in the noise: constant speed and
/// heading, plus a longitudinal acceleration a and a yaw rate w held over the step.
EkfState ekfMotion(const EkfState& s, double dt_s, double accel_mps2 = 0.0,
                   double yaw_rate_radps = 0.0);
/// F = df/ds at a = w = 0.
EkfCovariance ekfMotionJacobian(const EkfState& s, double dt_s);
/// G = df/d[a, w] at a = w = 0 (Q = G diag(sigma_a^2, sigma_w^2) G^T).
Eigen::Matrix<double, 4, 2> ekfNoiseJacobian(const EkfState& s, double dt_s);

struct EkfOptions {
  double accel_sd_mps2 = 1.0;      ///< sigma_a of the longitudinal acceleration, m/s^2, > 0
  double yaw_rate_sd_radps = 0.1;  ///< sigma_w of the yaw rate without a gyroscope, rad/s, > 0
  double gyro_sd_radps = 0.01;     ///< sigma_w with the gyroscope's yaw rate, rad/s, > 0
  double fix_sd_m = 1.0;  ///< sigma of each coordinate of a fix without a covariance, m, > 0
  /// Noise of one row of eq. (loc_WLS), m, > 0: R = fix_row_sd^2 position_covariance_unit. The
  /// rows' errors are c times the delay error (0.1 ns: 0.03 m) plus the path length times the
  /// angle error (30 m x 0.2 deg: 0.1 m) and the model's misfit (F-MOMP's bias, diffuse paths).
  double fix_row_sd_m = 0.2;
  /// sigma of VO-ChAT's heading, rad, > 0 (0.3 deg: VO-ChAT's p80 error on the paper's dataset
  /// and ours, results/models/README.md).
  double heading_sd_rad = 0.3 * 3.14159265358979323846 / 180.0;
  bool use_heading = true;   ///< fuse VO-ChAT's heading when it ran
  bool use_odometry = true;  ///< fuse the odometer's speed and drive varpi with the gyroscope
  /// Probability of the chi-square(2) NIS gate, in (0, 1]; 1 disables gating.
  double gate_probability = 0.999;
  /// Rejected fixes in a row after which the next fix re-centres the filter, >= 1.
  int max_consecutive_rejections = 10;

  bool IsValid(std::string* why) const;
};

/// Initial knowledge besides the first fix (speed from odometry or the speed limit, heading from
/// the orientation estimate or the road).
struct EkfPrior {
  double position_sd_m = 1.0;  ///< sigma of the first fix's coordinates, m, > 0
  double speed_mps = 0.0;
  double speed_sd_mps = 10.0;  ///< > 0
  double heading_rad = 0.0;
  double heading_sd_rad = 0.2;  ///< > 0
};

enum class EkfUpdateStatus {
  kAccepted,        ///< fix fused
  kGated,           ///< fix rejected by the NIS gate
  kRecentred,       ///< after a run of rejections: position reset to this fix
  kNotInitialised,  ///< initialize() first
  kBadInput,        ///< non-finite fix or covariance not positive definite
};

const char* toString(EkfUpdateStatus status);

class PoseEkf {
 public:
  explicit PoseEkf(EkfOptions options = {});

  const EkfOptions& options() const { return options_; }
  bool initialized() const { return initialized_; }

  void initialize(const Eigen::Vector2d& first_fix_m, const EkfPrior& prior);
  /// Time update over dt_s >= 0 (no-op before initialize()); `yaw_rate_radps` is the
  /// gyroscope's (NaN: none).
  void predict(double dt_s, double yaw_rate_radps = std::numeric_limits<double>::quiet_NaN());
  /// Measurement update with a fix of covariance fix_sd^2 I. `nis` (optional) gets nu^T S^-1 nu.
  EkfUpdateStatus update(const Eigen::Vector2d& fix_m, double* nis = nullptr);
  /// Measurement update with an explicit 2x2 fix covariance.
  EkfUpdateStatus update(const Eigen::Vector2d& fix_m, const Eigen::Matrix2d& fix_covariance,
                         double* nis = nullptr);
  /// Heading update z = varpi + n, n ~ N(0, sd^2) (innovation wrapped to (-pi, pi]).
  EkfUpdateStatus updateHeading(double heading_rad, double sd_rad);
  /// Speed update z = v + n, n ~ N(0, sd^2).
  EkfUpdateStatus updateSpeed(double speed_mps, double sd_mps);

  const EkfState& state() const { return x_; }
  const EkfCovariance& covariance() const { return p_; }
  Eigen::Vector2d position() const { return x_.head<2>(); }
  double speed() const { return x_(2); }
  double heading() const { return x_(3); }
  int consecutiveRejections() const { return rejections_; }

 private:
  EkfOptions options_;
  bool initialized_ = false;
  EkfState x_ = EkfState::Zero();
  EkfCovariance p_ = EkfCovariance::Identity();
  int rejections_ = 0;
  double gate_ = 0.0;  ///< chi-square(2) quantile
};

}  // namespace canyon::tracker
