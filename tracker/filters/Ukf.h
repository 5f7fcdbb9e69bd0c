#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tracker/localization/LocalizationTypes.h"
#include "tracker/localization/PathSelection.h"

// UKF baseline in the manner of Bader et al. 2024 ("Leveraging single-bounce reflections and
// onboard motion sensors for enhanced 5G positioning", IEEE T-ITS), the prior work of the paper's
// Sec. IV-C: identify the LOS and single-bounce paths among the channel estimates, then fuse their
// geometry (delays and angles, not position fixes) with odometry in an unscented Kalman filter.
// As in the paper's comparison it is fed with F-MOMP estimates (LocalizationPath), not ideal
// parameters. docs/localization.md lists what is reproduced and what is not.
//
// State  s = [x, y, v, varpi, b, b_dot]: vehicle centre (m), speed (m/s), heading (rad),
// b = v_c t_off (m, the WLS's [o]_3 convention: c delay_rx = path length - b) and its drift
// b_dot (m/s). Bader et al. remove the clock offset with round-trip-time ranging; this product's
// receiver has no RTT, so the offset and its drift are states.
//
// Motion:   x' = x + v cos(varpi) dt,  y' = y + v sin(varpi) dt,  v' = v,
//           varpi' = varpi + omega_gyro dt (omega_gyro = 0 without a gyroscope),
//           b' = b + b_dot dt,  b_dot' = b_dot;
//           Q: piecewise-constant acceleration / yaw-rate noise as in Ekf.h, plus a clock random
//           walk (white b, integrated b_dot).
// Odometry: the odometer speed is a direct measurement of v (linear update).
// LOS path of array a (r_a = [r_v + R(varpi) o_a; h_v], Delta = r_a - r_B):
//           z = [c delay_rx, phi^az_local, phi^el, theta^az_local, theta^el]
//           h = [|Delta| - b, az(Delta) - BS boresight, el(Delta), az(-Delta) - varpi - yaw_a,
//                el(-Delta)].
// Single-bounce path: the scatterer lies on the measured DoD at the distance the measured path
//           length R = c delay_rx + b fixes: d_phi = (R^2 - |Delta|^2) / (2 (R - phi . Delta)),
//           s = r_B + d_phi phi; then z = [theta^az_local, theta^el] with h = the direction from
//           r_a to s. The DoD and delay noise enter h non-additively: they are augmented to the
//           sigma points (9-dimensional UT), so their uncertainty is propagated exactly.
// Identification (Bader et al. use a classifier trained on 3.6 M ray-traced samples; not
// reproduced): the paths passing PathSelection (gain, height rule with b-hat); per array the
// earliest path whose global AoA (with the predicted heading) is within los_angle_tolerance of
// the reversed AoD is the LOS, the others single-bounce candidates; every path update is gated
// by its NIS (chi-square), which removes higher-order paths the geometry contradicts.
// Single-bounce paths hardly longer than the LOS (min_single_bounce_excess_m) are left out.
namespace canyon::tracker {

inline constexpr int kUkfStateSize = 6;
using UkfState = Eigen::Matrix<double, kUkfStateSize, 1>;
using UkfCovariance = Eigen::Matrix<double, kUkfStateSize, kUkfStateSize>;

/// State indices.
enum UkfIndex : int { kUkfX = 0, kUkfY = 1, kUkfV = 2, kUkfHeading = 3, kUkfB = 4, kUkfBDot = 5 };

struct UkfOptions {
  // --- process ----------------------------------------------------------------------------
  double accel_sd_mps2 = 1.0;      ///< longitudinal acceleration sigma, m/s^2, > 0
  double yaw_rate_sd_radps = 0.1;  ///< yaw-rate sigma without a gyroscope, rad/s, > 0
  double gyro_sd_radps = 0.01;     ///< gyroscope yaw-rate noise sigma, rad/s, > 0
  /// Clock: white-noise density of b (m / sqrt(s)) and of b_dot (m/s / sqrt(s)), > 0.
  double clock_offset_noise_m_per_sqrt_s = 0.05;
  double clock_drift_noise_mps_per_sqrt_s = 0.05;
  // --- measurements -------------------------------------------------------------------------
  double range_sd_m = 0.3;             ///< c delay_rx, m, > 0
  double aod_sd_rad = degToRad(0.5);   ///< AoD az and el, rad, > 0
  double aoa_sd_rad = degToRad(1.0);   ///< AoA az and el, rad, > 0
  double odometer_speed_sd_mps = 0.1;  ///< when Odometry::speed_sd_mps is absent, m/s, > 0
  // --- identification ---------------------------------------------------------------------
  PathSelectionOptions selection;  ///< gain threshold and height rule (b-hat as offset)
  double los_angle_tolerance_rad = degToRad(5.0);  ///< angle(theta, -phi) of a LOS, rad, > 0
  bool use_single_bounce = true;                   ///< false: LOS paths only
  /// Single-bounce paths whose excess length over the LOS, R - |r_a - r_B| at the predicted
  /// state, is below this are not used, m, >= 0: there d_phi = (R^2 - |Delta|^2) /
  /// (2 (R - phi . Delta)) is 0/0-like and the model so nonlinear in the delay noise that the
  /// UKF becomes overconfident (far ground bounces: 0.2-1 m of excess).
  double min_single_bounce_excess_m = 1.5;
  double gate_probability = 0.999;  ///< chi-square NIS gate per path, (0, 1]
  // --- unscented transform (scaled UT, Julier / van der Merwe) ----------------------------
  double ut_alpha = 1.0;  ///< spread, (0, 1]
  double ut_beta = 2.0;   ///< prior knowledge (2: Gaussian), >= 0
  double ut_kappa = 0.0;  ///< secondary scaling, n + kappa > 0

  bool IsValid(std::string* why) const;
};

/// Initial state and its (diagonal) uncertainty, e.g. from the first WLS fix.
struct UkfPrior {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double position_sd_m = 1.0;
  double speed_mps = 0.0;
  double speed_sd_mps = 2.0;
  double heading_rad = 0.0;
  double heading_sd_rad = 0.05;
  double c_t_off_m = 0.0;  ///< b
  double c_t_off_sd_m = 1.0;
  double drift_mps = 0.0;      ///< b_dot
  double drift_sd_mps = 15.0;  ///< 0.05 ppm of v_c
};

/// Onboard motion sensors for one step.
struct Odometry {
  std::optional<double> speed_mps;       ///< odometer speed
  std::optional<double> speed_sd_mps;    ///< its sigma; absent: UkfOptions::odometer_speed_sd_mps
  std::optional<double> yaw_rate_radps;  ///< gyroscope yaw rate (drives the heading prediction)
};

enum class UkfPathRole {
  kNotSelected,      ///< failed PathSelection (gain / height rule)
  kLos,              ///< used as the LOS of its array
  kSingleBounce,     ///< used as a single-bounce path
  kGated,            ///< identified but its NIS exceeded the gate
  kInvalidGeometry,  ///< the model could not be evaluated (e.g. path shorter than the LOS)
  kNearLos,          ///< single-bounce candidate with less than min_single_bounce_excess_m
  kUnused,           ///< single-bounce candidate while use_single_bounce is false
};

const char* toString(UkfPathRole role);

struct UkfUpdateReport {
  std::vector<UkfPathRole> roles;  ///< one per input path
  int num_los = 0;
  int num_single_bounce = 0;
  int num_gated = 0;
};

class BaderUkf {
 public:
  explicit BaderUkf(LocalizationGeometry geometry = {}, UkfOptions options = {});

  const UkfOptions& options() const { return options_; }
  bool initialized() const { return initialized_; }
  void initialize(const UkfPrior& prior);

  /// Time update over dt_s >= 0; uses the gyroscope yaw rate of `odometry` when present.
  void predict(double dt_s, const Odometry& odometry = {});
  /// Odometer speed update (no-op without a speed). False if skipped.
  bool updateOdometry(const Odometry& odometry);
  /// Identification and sequential LOS / single-bounce updates with this step's paths.
  UkfUpdateReport updatePaths(const std::vector<LocalizationPath>& paths);

  const UkfState& state() const { return x_; }
  const UkfCovariance& covariance() const { return p_; }
  Eigen::Vector2d position() const { return x_.head<2>(); }
  double heading() const { return x_(kUkfHeading); }
  double cTOff_m() const { return x_(kUkfB); }

 private:
  LocalizationGeometry geometry_;
  UkfOptions options_;
  bool initialized_ = false;
  UkfState x_ = UkfState::Zero();
  UkfCovariance p_ = UkfCovariance::Identity();
};

}  // namespace canyon::tracker
