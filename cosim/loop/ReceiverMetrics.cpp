#include "cosim/loop/ReceiverMetrics.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"
#include "cosim/loop/ReceiverLoop.h"
#include "cosim/loop/RoadPriorOfConfig.h"
#include "cosim/records/SummaryFile.h"
#include "cosim/records/TrackingCsv.h"

namespace canyon::cosim {

ReceiverMetrics::ReceiverMetrics(const CosimConfig& config, const radio::BsArray& bs)
    : config_(config), channel_errors_(bs, config.ego_arrays), road_prior_(roadPriorOf(config)) {}

void ReceiverMetrics::add(const ReceiverEstimates& est, const channel::PathSet& true_paths,
                          const Eigen::Vector2d& truth, double true_heading_rad,
                          double clock_error_s) {
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const tracker::ArrayChannelEstimate* e = est.channels[a];
    if (!e) continue;
    channel_errors_.add(*e, a, true_paths[a], true_heading_rad, clock_error_s);
    fmomp_detected_steps_[static_cast<std::size_t>(a)] += e->num_detected > 0 ? 1 : 0;
  }
  static const tracker::ReceiverOutput kNoPose;
  const tracker::ReceiverOutput& r = est.pose ? *est.pose : kNoPose;
  const EstimateErrors e = estimateErrors(r, truth);
  if (r.wls_ok)
    wls_error_m_.push_back(e.wls_m);
  else
    ++no_fix_steps_;
  if (r.ekf_valid) ekf_error_m_.push_back(e.ekf_m);
  if (r.ukf_valid) ukf_error_m_.push_back(e.ukf_m);
  if (r.vpchat_valid) vpchat_error_m_.push_back(e.vpchat_m);
  if (r.fused_valid) fused_error_m_.push_back(e.fused_m);
  const auto heading_error_deg = [&](double heading_rad) {
    return std::abs(radio::wrapToPi(heading_rad - true_heading_rad)) * 180.0 / kPi;
  };
  if (r.vochat_valid) vochat_error_deg_.push_back(heading_error_deg(r.vochat_heading_rad));
  // The orientation baselines: the map's road direction (its error where the vehicle is; an
  // evaluation figure, not the receiver's query), the EKF's heading state.
  road_heading_error_deg_.push_back(heading_error_deg(road_prior_.headingAt(truth)));
  if (r.ekf_valid) ekf_heading_error_deg_.push_back(heading_error_deg(r.ekf_heading_rad));
  if (r.fused_valid) fused_heading_error_deg_.push_back(heading_error_deg(r.fused_heading_rad));
}

void ReceiverMetrics::addTimes(std::span<const ReceiverStageTime> stages, double whole_ms) {
  const auto add = [&](const char* name, double ms) {
    for (auto& [n, sum] : stage_ms_)
      if (n == name) {
        sum += ms;
        return;
      }
    stage_ms_.emplace_back(name, ms);
  };
  if (stages.empty()) add("receiver", whole_ms);
  for (const ReceiverStageTime& s : stages) add(s.name, s.ms);
}

void ReceiverMetrics::addTo(nlohmann::ordered_json* summary, int steps,
                            const tracker::ArrayTrackerCounters& c) const {
  const double n = std::max(1, steps);
  static const char* kNames[radio::kNumEgoArrays] = {"front", "back", "right", "left"};
  (*summary)["orientation_mode"] = config_.tracker.orientation;
  if (!wls_error_m_.empty())
    (*summary)["position_error_m"]["wls"] = percentileSummary(wls_error_m_);
  if (!ekf_error_m_.empty())
    (*summary)["position_error_m"]["ekf"] = percentileSummary(ekf_error_m_);
  if (!ukf_error_m_.empty())
    (*summary)["position_error_m"]["ukf"] = percentileSummary(ukf_error_m_);
  if (!vpchat_error_m_.empty())
    (*summary)["position_error_m"]["vpchat"] = percentileSummary(vpchat_error_m_);
  if (!fused_error_m_.empty())
    (*summary)["position_error_m"]["fused"] = percentileSummary(fused_error_m_);
  if (!vochat_error_deg_.empty())
    (*summary)["orientation_error_deg"]["vochat"] = percentileSummary(vochat_error_deg_);
  if (!road_heading_error_deg_.empty())
    (*summary)["orientation_error_deg"]["road_direction"] =
        percentileSummary(road_heading_error_deg_);
  if (!ekf_heading_error_deg_.empty())
    (*summary)["orientation_error_deg"]["ekf"] = percentileSummary(ekf_heading_error_deg_);
  if (!fused_heading_error_deg_.empty())
    (*summary)["orientation_error_deg"]["fused"] = percentileSummary(fused_heading_error_deg_);
  (*summary)["channel_error"] = channel_errors_.summary();
  nlohmann::ordered_json& track = (*summary)["track"];
  track["no_fix_steps"] = no_fix_steps_;
  track["losses"] = c.losses;
  track["reacquisitions"] = c.reacquisitions;
  track["losses_per_100_steps"] = 100.0 * c.losses / n;
  // The share of steps each estimator gave an output, beside its percentiles.
  nlohmann::ordered_json& av = (*summary)["availability"];
  av["wls"] = static_cast<double>(wls_error_m_.size()) / n;
  av["ekf"] = static_cast<double>(ekf_error_m_.size()) / n;
  if (config_.tracker.ukf) av["ukf"] = static_cast<double>(ukf_error_m_.size()) / n;
  if (!config_.tracker.vpchat_model.empty())
    av["vpchat"] = static_cast<double>(vpchat_error_m_.size()) / n;
  if (!config_.tracker.vochat_model.empty())
    av["vochat"] = static_cast<double>(vochat_error_deg_.size()) / n;
  if (config_.tracker.fused) av["fused"] = static_cast<double>(fused_error_m_.size()) / n;
  for (int a = 0; a < radio::kNumEgoArrays; ++a)
    av["fmomp"][kNames[a]] = fmomp_detected_steps_[static_cast<std::size_t>(a)] / n;
}

void ReceiverMetrics::addTimesTo(nlohmann::ordered_json* timing, int steps) const {
  const double n = std::max(1, steps);
  for (const auto& [name, sum] : stage_ms_) (*timing)[name] = sum / n;
}

}  // namespace canyon::cosim
