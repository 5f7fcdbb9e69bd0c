#pragma once

#include <string>

#include <Eigen/Core>

#include "tracker/pipeline/ReceiverPipeline.h"

// tracking.csv (docs/outputs.md): one row per step, the receiver's estimates beside their errors
// against the truth. One formatter, so a replay of records.h5 can be compared with the run's
// file byte for byte.
namespace canyon::cosim {

/// Errors of a step's estimates, m; -1 for an estimate the step did not give.
struct EstimateErrors {
  double wls_m = -1.0, ekf_m = -1.0, ukf_m = -1.0, vpchat_m = -1.0;
};

EstimateErrors estimateErrors(const tracker::ReceiverOutput& r, const Eigen::Vector2d& true_xy_m);

/// The header line, with its newline.
std::string trackingCsvHeader();
/// One row, with its newline. `true_clock_error_s`: the clock error the radio applied.
std::string trackingCsvRow(int step, const tracker::ReceiverOutput& r,
                           const Eigen::Vector2d& true_xy_m, double true_clock_error_s);

}  // namespace canyon::cosim
