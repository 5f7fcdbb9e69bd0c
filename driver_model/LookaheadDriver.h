#pragma once

#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>

#include "driver_model/LanePolyline.h"

// The seed paper's driver look-ahead steering model (Sec. II, "System Model", after van der
// Ploeg et al. 2023): the driver looks at an aim point on the lane centreline v*T_la ahead and
// steers to cancel the bearing error to it. The paper's discrete equations are
//   eta(tau, T_la) = heading*(tau + T_la) - heading(tau)                            (bearing)
//   delta(n+1)     = K_e (delta(n) + T_e (eta(n+1, T_la - dt) - eta(n, T_la)) / dt) + n_delta
//   heading(n+1)   = heading(n) + w(n) delta(n) dt,          w ~ N(w_mean, w_sd^2)
//   position(n+1)  = position(n) + dt v(n) (cos heading(n), sin heading(n))
// Read literally, the delta recursion multiplies delta by K_e = 2 every step and diverges. This
// implementation keeps every element; delta's target is the lead-compensated bearing error
// scaled by the paper's own eq. (bearAng), eta = int_tau^{tau+T_la} w delta dt ~ w_mean delta
// T_la, so that w*delta is a heading rate; delta(n) on the right becomes a first-order
// (neuromuscular) lag toward that target:
//   target(n) = K_e (eta(n, T_la) + T_e (eta(n, T_la - dt) - eta(n-1, T_la)) / dt) / (w_mean T_la)
//   delta(n)  = delta_c(n) + n_delta(n),  delta_c(n) = delta_c(n-1) + a (target(n) - delta_c(n-1))
// with a = 1 - exp(-dt / T_n), eta(n, T_la - dt) the bearing error at step n to the aim point
// chosen at step n-1 (the same point, now dt closer), and n_delta a Gauss-Markov process with
// sd sigma_delta. K_e = 2 is exactly pure pursuit (heading rate 2 eta / T_la = 2 v sin(eta) / L
// on a circle); the loop is speed-independent in time: for the defaults its dominant poles are
// -1.6 +- 2.2i rad/s (zeta ~ 0.6), so a 1 m offset is < 0.3 m within 1 s and gone (< 2 cm) within
// 3 s at any speed. Derivation, stability and the noise calibration: docs/driver_model.md.
namespace canyon::driver {

struct LookaheadDriverOptions {
  /// T_la [s]: look-ahead time; the aim point lies v*T_la ahead along the centreline. (0, 5].
  double lookahead_s = 0.5;
  /// K_e [-]: driver gain on the bearing error; 2 is pure pursuit. (0, 10].
  double gain_Ke = 2.0;
  /// T_e [s]: lead time constant on the bearing-error rate. [0, 2].
  double lead_Te_s = 0.2;
  /// Mean of the steering rate w [rad/s], drawn once per step. (0, 10].
  double steer_rate_mean_radps = 1.3;
  /// Standard deviation of w [rad/s]. [0, steer_rate_mean_radps / 3] (so w > 0 but for ~1e-3 of
  /// draws).
  double steer_rate_sd_radps = 0.17;
  /// sigma_delta [-, the unit of delta; w_mean * sigma_delta is a heading rate in rad/s]:
  /// stationary standard deviation of the control noise n_delta. The default 0.04 (a
  /// heading-rate noise of 3 deg/s sd, correlated over 0.5 s) gives lane-keeping wander of
  /// ~0.3 deg typical and 1-2 deg peak heading error, and at 60 km/h ~0.04 m typical, ~0.25 m peak
  /// lateral offset: cosim's `smooth` profile. Its default `paper` profile (0.52, white, T_n
  /// 0.01 s) is fitted to the authors' recorded trajectories, which jitter far more from step to
  /// step (docs/driver_model.md "Profiles"). [0, 1].
  double control_noise_sd = 0.04;
  /// Correlation time of n_delta [s]: n_delta is a first-order Gauss-Markov process (exact
  /// discretisation, so its statistics do not depend on dt). 0 draws it independently each
  /// step (the paper's literal white noise; its effect then scales with sqrt(dt)). [0, 60].
  double control_noise_corr_time_s = 0.5;
  /// T_n [s]: neuromuscular lag of delta toward its target (first order, exact in dt). It
  /// removes a step-to-step chatter the lead term's own-yaw-rate feedback causes at -K_e T_e /
  /// T_la = -0.8 per step without it. 0 = no lag. [0, 1] and < lookahead_s + gain_Ke * lead_Te_s
  /// (the loop's stability limit).
  double neuromuscular_lag_s = 0.1;
  /// Floor on the aim distance v*T_la [m], so the bearing stays defined at standstill. Only
  /// acts below min_lookahead_m / T_la (7.2 km/h for the defaults). (0, 50].
  double min_lookahead_m = 1.0;
  /// Below this speed the heading rate w*delta is scaled by v / full_steer_speed_mps: a car
  /// cannot yaw while standing still. 0 disables the fade (the paper's model at every speed).
  /// [0, 10] m/s.
  double full_steer_speed_mps = 1.0;

  /// True when every field is in range (and, with neuromuscular_lag_s = 0, K_e T_e / T_la < 1);
  /// otherwise false and, when `why` is not null, a message naming the field, its value and the
  /// allowed range.
  bool IsValid(std::string* why) const;
};

/// The ego's planar pose: footprint centre and heading (CCW from +x, not wrapped: continuous).
struct VehiclePose2 {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
};

class LookaheadDriver {
 public:
  /// Throws std::invalid_argument when `options` is not valid or the pose is not finite.
  LookaheadDriver(const LookaheadDriverOptions& options, LanePolyline lane, std::uint64_t seed,
                  const VehiclePose2& initial_pose);

  /// Advances one step of `dt_s` at the longitudinal speed `speed_mps` (from SUMO's car
  /// following) and returns the new pose. Computes eta(n), delta(n), draws w(n), then applies
  /// the paper's Euler updates with heading(n). Throws std::invalid_argument unless
  /// speed_mps >= 0 and 0 < dt_s < lookahead_s, both finite.
  VehiclePose2 step(double speed_mps, double dt_s);

  const VehiclePose2& pose() const { return pose_; }
  const LanePolyline& lane() const { return lane_; }
  const LookaheadDriverOptions& options() const { return options_; }
  /// Bearing error eta(n, T_la) [rad] of the last step (0 before the first step).
  double bearingError() const { return eta_rad_; }
  /// Bearing-error rate used in the last step's lead term [rad/s] (0 on the first step).
  double bearingErrorRate() const { return eta_rate_radps_; }
  /// Compensation delta(n) [-] of the last step, control noise included.
  double compensation() const { return delta_; }
  /// Control noise n_delta(n) [-] of the last step.
  double controlNoise() const { return noise_; }
  /// Steering rate w(n) [rad/s] drawn in the last step.
  double steerRate() const { return steer_rate_radps_; }
  /// The aim point of the last step, on the centreline v*T_la ahead of the projection.
  const Eigen::Vector2d& aimPoint() const { return aim_point_m_; }
  /// Number of steps taken.
  long steps() const { return steps_; }

 private:
  // Bearing error from the current pose to `target_m` [rad], wrapped to (-pi, pi].
  double bearingErrorTo(const Eigen::Vector2d& target_m) const;

  LookaheadDriverOptions options_;
  LanePolyline lane_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> standard_normal_{0.0, 1.0};
  VehiclePose2 pose_;
  Eigen::Vector2d aim_point_m_ = Eigen::Vector2d::Zero();
  double eta_rad_ = 0.0;
  double eta_rate_radps_ = 0.0;
  double delta_ = 0.0;
  double noise_ = 0.0;
  double steer_rate_radps_ = 0.0;
  double delta_command_ = 0.0;  ///< lagged part of delta (noise excluded)
  double previous_dt_s_ = 0.0;
  long steps_ = 0;
};

}  // namespace canyon::driver
