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
#include "cosim/loop/MisspecifiedSummary.h"
#include "cosim/records/OutputFile.h"
#include "cosim/records/TrajectoryRecord.h"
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
// supports it estimated this step. Writes mcrb.csv (one row per step), gives each step's bound
// to tracking.csv and records.h5, and summary.json's mcrb, error_budget and channel_gospa
// blocks (MisspecifiedSummary).
namespace canyon::cosim {

class MisspecifiedMetrics {
 public:
  MisspecifiedMetrics(const radio::RadioOptions& radio, const radio::BsArray& bs,
                      const radio::EgoArrayLayout& layout, const tracker::FMompOptions& fmomp,
                      const MisspecifiedMetricsOptions& options,
                      const std::filesystem::path& csv_path);

  /// One step, after the receiver ran on `measurements`. `crlb_position_m` is the classic
  /// bound of the step (NaN when off). Returns the step's bound (the values of its mcrb.csv
  /// row; NaN off the computed steps).
  StepMisspecifiedBound add(std::int64_t step, const radio::Measurements& measurements,
                            const channel::PathSet& paths, const Eigen::Vector2d& center_m,
                            double heading_rad, double clock_error_s,
                            const tracker::ChannelTracker& channel,
                            const tracker::ReceiverOutput& r, double crlb_position_m);

  void addTo(nlohmann::ordered_json* summary) const { summary_.addTo(summary); }
  double msPerStep() const { return steps_ > 0 ? ms_ / steps_ : 0.0; }
  void close() { csv_.close(); }

 private:
  MisspecifiedMetricsOptions options_;
  radio::BsArray bs_;
  radio::EgoArrayLayout layout_;
  bounds::MisspecifiedBoundCalculator calc_;
  MisspecifiedSummary summary_;  ///< validates the options
  std::unique_ptr<tracker::FMomp> fmomp_;
  OutputFile csv_;
  int steps_ = 0;
  double ms_ = 0.0;
};

}  // namespace canyon::cosim
