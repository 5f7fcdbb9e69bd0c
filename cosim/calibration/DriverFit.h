#pragma once

#include <string>
#include <vector>

#include "cosim/calibration/MotionStatistics.h"
#include "driver_model/LookaheadDriver.h"

// Fits the free parameters of the paper's driver model (driver_model/LookaheadDriver) to the
// motion statistics of recorded trajectories (docs/driver_model.md "Calibration"). The model's
// structure and the paper's constants (T_la, K_e, T_e, w_mean) stay; the fit moves only what
// the paper leaves open: the control noise's level and correlation time and the neuromuscular
// lag, each within a range a driver can physically have. The steering rate's spread is the
// paper's (sigma_w = 0.17 rad/s).
namespace canyon::cosim {

struct DriverSimulationOptions {
  double speed_mps = 60.0 / 3.6;  ///< constant speed on a straight lane, > 0
  double dt_s = 0.01;             ///< step, (0, lookahead_s)
  int steps = 190;     ///< steps of each simulated trajectory (the recorded length), >= 3
  int seeds = 64;      ///< trajectories, >= 1
  int first_seed = 1;  ///< their driver seeds: first_seed .. first_seed + seeds - 1, >= 0
  /// Driving before the window, s (>= 0): the recorded cars were already driving, so the
  /// window starts in the wander's stationary state, not on the centreline.
  double burn_in_s = 5.0;

  bool IsValid(std::string* why) const;
};

/// The lane-keeping motion of `driver` on a straight lane: `seeds` trajectories of `steps` steps
/// after the burn-in, heading and lateral offset per step.
std::vector<MotionTrace> simulateDriver(const driver::LookaheadDriverOptions& driver,
                                        const DriverSimulationOptions& options);

/// The distance between two sets of statistics the fit minimises: squared log ratios of the
/// heading change p50, heading deviation p50 and p95, lateral deviation p95 and the square roots
/// of the three band powers, plus ((acf1 - acf1') / 0.1)^2.
double motionMismatch(const MotionStatistics& simulated, const MotionStatistics& target);

/// One fitted parameter with its allowed range.
struct FittedParameter {
  std::string key;  ///< the configuration key, e.g. "driver.control_noise_sd"
  double value = 0.0, lower = 0.0, upper = 0.0;
};

struct DriverFitResult {
  driver::LookaheadDriverOptions fitted;
  std::vector<FittedParameter> parameters;
  MotionStatistics simulated;  ///< of `fitted`, with the fit's simulation options
  double mismatch = 0.0;
  int evaluations = 0;
};

/// Fits control_noise_sd in [0.005, 1], control_noise_corr_time_s in [0, 1] s and
/// neuromuscular_lag_s in [0, 0.3] s to `target`, starting from `start` (whose other fields are
/// kept): a coarse grid, then NLopt's Sbplx. Deterministic (the same seeds for every evaluation).
DriverFitResult fitDriver(const MotionStatistics& target,
                          const driver::LookaheadDriverOptions& start,
                          const DriverSimulationOptions& options);

}  // namespace canyon::cosim
