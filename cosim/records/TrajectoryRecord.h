#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "channel/Path.h"
#include "channel/bounds/CrlbTypes.h"
#include "channel/radio/ArrayLayout.h"
#include "tracker/fmomp/ChannelEstimate.h"

// Everything one run knows about one ego trajectory, step by step: ground truth (pose, true
// paths, clock error) next to what the receiver estimated (F-MOMP's Z per array, the fixes of
// every estimator). It is what `records.h5` and the datasets of `cosim dataset` hold (one HDF5
// group per trajectory, docs/dataset.md) and what `cosim train` builds its samples from.
// Truth fields are for records, training targets and metrics only; the receiver never sees them.
namespace canyon::cosim {

/// An estimate of a 2-D position that may be missing at a step.
struct PositionFix {
  bool valid = false;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
};

/// The misspecified bound of a step (metrics.mcrb_every_steps; docs/crlb.md, "Misspecified
/// bound"), the values of the step's row of mcrb.csv. NaN where not computed (steps off the
/// every-N grid) or not bounded.
struct StepMisspecifiedBound {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  using PerArray = std::array<double, radio::kNumEgoArrays>;
  static constexpr PerArray nanPerArray() {
    PerArray a{};
    for (double& x : a) x = kNaN;
    return a;
  }
  bool computed = false;          ///< step % metrics.mcrb_every_steps == 0
  double lb_position_m = kNaN;    ///< pose LB: sqrt(trace_xy LB_p), MCRB_p plus the bias
  double mcrb_position_m = kNaN;  ///< pose MCRB: sqrt(trace_xy MCRB_p)
  /// Per array, its reference path's (the LOS, else the strongest true path) delay LB and
  /// MCRB (std), s.
  PerArray lb_delay_s = nanPerArray();
  PerArray mcrb_delay_s = nanPerArray();
};

struct TrajectoryStep {
  int step = 0;
  double time_s = 0.0;

  // --- ground truth ---
  Eigen::Vector2d true_xy_m = Eigen::Vector2d::Zero();  ///< centre of the ego's footprint
  double true_heading_rad = 0.0;                        ///< CCW from +x
  double true_speed_mps = 0.0;
  double true_clock_error_s = 0.0;               ///< receiver clock error the radio applied
  std::array<bool, radio::kNumEgoArrays> los{};  ///< a LOS path exists for the array
  channel::PathSet true_paths;                   ///< per array, as the path source gave them
  /// Cramer-Rao bound of the step (metrics.crlb; docs/crlb.md): from the true paths and the
  /// step's measurement model. `computed` false when it was not computed.
  bounds::StepBound crlb;
  /// The misspecified bound of the step (metrics.mcrb_every_steps with our receiver).
  StepMisspecifiedBound mcrb;

  // --- the receiver's own view (no truth) ---
  /// Per array: F-MOMP's Z (N_est x 6, tracker::ZColumn; AoA local to the array, delay on the
  /// receiver's clock) and which rows are detected paths. Exactly `num_paths` rows each (NaN
  /// rows when the array had no estimate at the step).
  std::array<tracker::ZMatrix, radio::kNumEgoArrays> z;
  std::array<std::vector<std::uint8_t>, radio::kNumEgoArrays> z_detected;
  int selected_array = -1;  ///< array used for localisation (by estimated power), -1 none
  /// Heading the AoA were compensated with this step (tracker.orientation; NaN for "none").
  double compensation_heading_rad = 0.0;
  PositionFix wls;                 ///< single-shot WLS fix
  double wls_clock_error_s = 0.0;  ///< WLS estimate of the receiver clock error
  PositionFix ekf, ukf, vpchat;
  bool vochat_valid = false;
  double vochat_heading_rad = 0.0;
  /// The fused pose estimate (tracker.fused; tracker/localization/FusedPose.h); heading NaN when
  /// not valid.
  PositionFix fused;
  double fused_heading_rad = 0.0;
  /// Odometry given to the UKF (noisy speed and yaw rate, synthesised from truth like the
  /// radio measurements are).
  double odometry_speed_mps = 0.0;
  double odometry_yaw_rate_rps = 0.0;
};

struct TrajectoryRecord {
  int index = 0;           ///< trajectory number within a dataset
  std::uint64_t seed = 0;  ///< run.seed of the run that produced it
  double start_x_m = 0.0;  ///< ego.start_x_m
  int lane = 0;            ///< ego.lane
  std::string end;         ///< how the run ended (RunEnd as text)
  std::string config_ini;  ///< the effective config, reruns the trajectory
  int num_paths = 5;       ///< N_est (rows of every z; 0 when the tracker did not run)
  double dt_s = 0.01;      ///< step length
  /// "train" or "test" in the files of `cosim dataset`; empty in a run's records.h5.
  std::string split;
  /// The steps carry the fused estimate (tracker.fused): records.h5 has its datasets.
  bool fused = false;
  /// The steps carry the misspecified bound (metrics.mcrb_every_steps > 0 with our receiver):
  /// records.h5 has its group mcrb/ and tracking.csv its columns.
  bool mcrb = false;
  std::vector<TrajectoryStep> steps;
};

}  // namespace canyon::cosim
