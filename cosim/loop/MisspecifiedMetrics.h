#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "channel/Path.h"
#include "channel/bounds/MisspecifiedBound.h"
#include "channel/bounds/PoseMisspecifiedBound.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"
#include "cosim/loop/Gospa.h"
#include "cosim/records/OutputFile.h"
#include "tracker/fmomp/ChannelTracker.h"
#include "tracker/fmomp/FMomp.h"
#include "tracker/pipeline/ReceiverPipeline.h"

// Truth-side metrics of issue 30 (docs/crlb.md, "Misspecified bound"): per step the GOSPA
// metric of each array's detected paths against its strong true paths, and every N steps the
// misspecified bound (channel and pose) and the error budget
//   measured = model limit (theta0 - theta_bar) + grid and greedy (F-MOMP(mu_bar) - theta0)
//            + noise (F-MOMP(y) - F-MOMP(mu_bar), expected size the MCRB)
//            + localisation (estimator - the efficient two-step fit of F-MOMP(y); positions),
// F-MOMP run on the noise-free mu_bar with the receiver's own options and, as priors, the
// supports it estimated this step. Writes mcrb.csv (one row per step) and summary.json's
// mcrb, error_budget and channel_gospa blocks.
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

class MisspecifiedMetrics {
 public:
  MisspecifiedMetrics(const radio::RadioOptions& radio, const radio::BsArray& bs,
                      const radio::EgoArrayLayout& layout, const tracker::FMompOptions& fmomp,
                      const MisspecifiedMetricsOptions& options,
                      const std::filesystem::path& csv_path);

  /// One step, after the receiver ran on `measurements`. `crlb_position_m` is the classic
  /// bound of the step (NaN when off).
  void add(std::int64_t step, const radio::Measurements& measurements,
           const channel::PathSet& paths, const Eigen::Vector2d& center_m, double heading_rad,
           double clock_error_s, const tracker::ChannelTracker& channel,
           const tracker::ReceiverOutput& r, double crlb_position_m);

  void addTo(nlohmann::ordered_json* summary) const;
  double msPerStep() const { return steps_ > 0 ? ms_ / steps_ : 0.0; }
  void close() { csv_.close(); }

 private:
  struct Budget {                         ///< one computed step
    double lb_m, mcrb_m, crlb_m, bias_m;  ///< the LB's parts on all of its paths
    double model_m, grid_m, noise_m;      ///< the budget's stages on the paths both runs saw
    std::array<double, 5> estimator_m, localisation_m;  ///< wls, ekf, ukf, vpchat, fused
  };
  struct ChannelBudget {  ///< one array's reference path on a computed step
    double lb_delay_ns, mcrb_delay_ns, model_delay_ns, grid_delay_ns, noise_delay_ns,
        measured_delay_ns;
    double lb_aoa_deg, model_aoa_deg, grid_aoa_deg, noise_aoa_deg, measured_aoa_deg;
  };

  MisspecifiedMetricsOptions options_;
  radio::BsArray bs_;
  radio::EgoArrayLayout layout_;
  bounds::MisspecifiedBoundCalculator calc_;
  std::unique_ptr<tracker::FMomp> fmomp_;
  OutputFile csv_;
  std::vector<Budget> budgets_;
  std::vector<ChannelBudget> channel_budgets_;
  std::vector<double> gospa_, gospa_localisation_rms_, gospa_missed_, gospa_false_;
  std::vector<double> gospa_delay_ns_, gospa_aoa_az_deg_, gospa_aod_az_deg_;
  int steps_ = 0, computed_ = 0, invalid_ = 0;
  double ms_ = 0.0, computed_ms_ = 0.0;
};

}  // namespace canyon::cosim
