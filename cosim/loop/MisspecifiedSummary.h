#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cosim/loop/Gospa.h"

// The run-level figures of the misspecified bound, the error budget and the GOSPA metric
// (docs/crlb.md, "Misspecified bound"): MisspecifiedMetrics computes them per step and adds
// them here; addTo writes summary.json's mcrb, error_budget and channel_gospa blocks
// (percentiles, RMS of the budget's parts, the share of steps below the LB).
namespace canyon::cosim {

struct MisspecifiedMetricsOptions {
  /// The bound and the budget are computed on steps with step % every_steps == 0, >= 1.
  int every_steps = 10;
  GospaOptions gospa;
  /// True paths within this of the array's strongest (|alpha|^2) count as strong: GOSPA's
  /// truth set, dB, > 0.
  double strong_path_range_db = 20.0;
  /// An F-MOMP estimate stands for a pseudo-true path (the budget's stages) when the one-to-one
  /// assignment pairs them within this normalised distance (resolution cells), > 0.
  double budget_gate = 1.0;
  bool IsValid(std::string* why) const;
};

/// The estimators of the budget, in the order of MisspecifiedStepBudget's arrays.
inline constexpr int kBudgetEstimators = 5;
inline constexpr const char* kBudgetEstimatorNames[kBudgetEstimators] = {"wls", "ekf", "ukf",
                                                                         "vpchat", "fused"};

/// One bounded step (m): the pose LB's parts and the budget's stages; NaN entries of an
/// estimator where it gave no fix.
struct MisspecifiedStepBudget {
  double lb_m, mcrb_m, crlb_m, bias_m;  ///< the LB's parts on all of its paths; the classic CRLB
  double model_m, grid_m, noise_m;      ///< the budget's stages on the paths both runs saw
  std::array<double, kBudgetEstimators> estimator_m, localisation_m;  ///< error, localisation
};

/// One array's reference path on a computed step: delay (ns) and AoA azimuth (deg).
struct MisspecifiedChannelBudget {
  double lb_delay_ns, mcrb_delay_ns, model_delay_ns, grid_delay_ns, noise_delay_ns,
      measured_delay_ns;
  double lb_aoa_deg, model_aoa_deg, grid_aoa_deg, noise_aoa_deg, measured_aoa_deg;
};

class MisspecifiedSummary {
 public:
  /// Throws std::invalid_argument naming the field of invalid options.
  explicit MisspecifiedSummary(const MisspecifiedMetricsOptions& options);

  /// A computed step that took `ms`; `bounded`: it gave a pose LB and budget (addBudget).
  void addComputedStep(double ms, bool bounded);
  void addBudget(const MisspecifiedStepBudget& b) { budgets_.push_back(b); }
  void addChannelBudget(const MisspecifiedChannelBudget& c) { channel_budgets_.push_back(c); }
  /// One array's GOSPA of one step.
  void addGospa(const GospaResult& g);
  /// The errors of one assigned (estimate, strong true path) pair of GOSPA.
  void addAssignedPair(double delay_ns, double aoa_az_deg, double aod_az_deg);

  void addTo(nlohmann::ordered_json* summary) const;

 private:
  MisspecifiedMetricsOptions options_;
  std::vector<MisspecifiedStepBudget> budgets_;
  std::vector<MisspecifiedChannelBudget> channel_budgets_;
  std::vector<double> gospa_, gospa_localisation_rms_, gospa_missed_, gospa_false_;
  std::vector<double> gospa_delay_ns_, gospa_aoa_az_deg_, gospa_aod_az_deg_;
  int computed_ = 0, invalid_ = 0;
  double computed_ms_ = 0.0;
};

}  // namespace canyon::cosim
