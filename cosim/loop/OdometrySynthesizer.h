#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>

#include "channel/TrafficSnapshot.h"
#include "tracker/filters/Ukf.h"

// The ego's onboard motion sensors, synthesised from the true trajectory as the radio
// measurements are synthesised from the true paths: an odometer speed and a gyroscope yaw rate
// with white Gaussian noise. Truth stays on this side; the receiver gets tracker::Odometry only.
namespace canyon::cosim {

/// [odometry]: sensors the UKF baseline fuses (Bader et al. 2024 use wheel odometry and a
/// gyroscope).
struct OdometryOptions {
  bool enabled = true;          ///< give the receiver odometry at all
  double speed_sd_mps = 0.1;    ///< odometer noise sigma, m/s, [0, 10]
  bool gyroscope = true;        ///< also give a yaw rate
  double gyro_sd_radps = 0.01;  ///< gyroscope noise sigma, rad/s, [0, 1]
  std::uint64_t seed = 0;       ///< set from run.seed (not a config key)

  bool IsValid(std::string* why) const;
};

class OdometrySynthesizer {
 public:
  explicit OdometrySynthesizer(const OdometryOptions& options);

  /// Sensors at `snapshot` (finite differences of the true pose over the last step, plus
  /// noise); nothing at the first step or when disabled.
  tracker::Odometry step(const channel::TrafficSnapshot& snapshot);

  /// The last true speed / yaw rate it measured (for records), 0 before the second step.
  double trueSpeed_mps() const { return true_speed_mps_; }

 private:
  OdometryOptions options_;
  std::mt19937_64 rng_;
  std::optional<channel::TrafficSnapshot> last_;
  double true_speed_mps_ = 0.0;
};

}  // namespace canyon::cosim
