#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "channel/Path.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/loop/ChannelErrors.h"
#include "cosim/loop/RoadPriorOfConfig.h"
#include "cosim/receiver/Receiver.h"

// The metrics of one receiver over a run (summary.json's orientation_mode, position_error_m,
// orientation_error_deg, channel_error, track, availability and the receiver's stage timings):
// its estimates against the truth of each step. Truth enters here, on the loop's side.
namespace canyon::cosim {

class ReceiverMetrics {
 public:
  ReceiverMetrics(const CosimConfig& config, const radio::BsArray& bs);

  /// One step's estimates against the truth.
  void add(const ReceiverEstimates& e, const channel::PathSet& true_paths,
           const Eigen::Vector2d& true_xy_m, double true_heading_rad, double clock_error_s);
  /// The stages of one step (Receiver::lastStageTimes(); `whole_ms` as "receiver" when empty).
  void addTimes(std::span<const ReceiverStageTime> stages, double whole_ms);

  /// orientation_mode ... availability into `summary`, over `steps` steps.
  void addTo(nlohmann::ordered_json* summary, int steps,
             const tracker::ArrayTrackerCounters& counters) const;
  /// The stage timings, ms per step, into `timing` (timing_ms_per_step).
  void addTimesTo(nlohmann::ordered_json* timing, int steps) const;

 private:
  CosimConfig config_;
  ChannelErrors channel_errors_;
  RoadPriorOfConfig road_prior_;  ///< the map's road direction
  std::vector<double> wls_error_m_, ekf_error_m_, ukf_error_m_, vpchat_error_m_, fused_error_m_;
  std::vector<double> fused_heading_error_deg_;  ///< fused estimate, deg
  std::vector<double> vochat_error_deg_;
  std::vector<double> road_heading_error_deg_, ekf_heading_error_deg_;  ///< baselines
  int no_fix_steps_ = 0;
  std::array<int, radio::kNumEgoArrays> fmomp_detected_steps_{};  ///< steps with a detected path
  std::vector<std::pair<std::string, double>> stage_ms_;          ///< sums, in first-seen order
};

}  // namespace canyon::cosim
