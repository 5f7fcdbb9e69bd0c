#pragma once

#include <string>

#include <Eigen/Core>

#include "channel/bounds/CrlbTypes.h"
#include "cosim/records/TrajectoryRecord.h"
#include "tracker/pipeline/ReceiverPipeline.h"

// tracking.csv (docs/outputs.md): one row per step, the receiver's estimates beside their errors
// against the truth. One formatter, so a replay of records.h5 can be compared with the run's
// file byte for byte.
namespace canyon::cosim {

/// Errors of a step's estimates, m; -1 for an estimate the step did not give.
struct EstimateErrors {
  double wls_m = -1.0, ekf_m = -1.0, ukf_m = -1.0, vpchat_m = -1.0, fused_m = -1.0;
};

EstimateErrors estimateErrors(const tracker::ReceiverOutput& r, const Eigen::Vector2d& true_xy_m);

/// The header line, with its newline; with `crlb` (metrics.crlb) the bound's columns
/// crlb_position_m, crlb_heading_deg, crlb_clock_ns, crlb_position_known_heading_m follow
/// wls_reason (NaN where the step has no bound); with `mcrb` (metrics.mcrb_every_steps > 0,
/// our receiver) the misspecified bound's columns lb_position_m, mcrb_position_m,
/// lb_delay_ns_<array>, mcrb_delay_ns_<array> (front, back, right, left) follow (NaN on the
/// steps it was not computed or not bounded); with `fused` (tracker.fused) the columns
/// fused_x_m, fused_y_m, fused_error_m, fused_heading_deg come last (NaN heading, error -1
/// where the step has no fused estimate).
std::string trackingCsvHeader(bool crlb = false, bool fused = false, bool mcrb = false);
/// One row, with its newline. `true_clock_error_s`: the clock error the radio applied;
/// `crlb`: the step's bound (truth side), whose columns are written when it is given; `fused`:
/// the fused estimate's columns; `mcrb`: the step's misspecified bound, whose columns are
/// written when it is given.
std::string trackingCsvRow(int step, const tracker::ReceiverOutput& r,
                           const Eigen::Vector2d& true_xy_m, double true_clock_error_s,
                           const bounds::StepBound* crlb = nullptr, bool fused = false,
                           const StepMisspecifiedBound* mcrb = nullptr);

}  // namespace canyon::cosim
