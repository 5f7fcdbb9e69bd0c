#include "tracker/fmomp/ChannelTracker.h"
#include "tracker/common/OptionCheck.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <omp.h>

namespace canyon::tracker {

bool ChannelTrackerOptions::IsValid(std::string* why) const {
  std::string inner;
  if (!back_lobe.IsValid(&inner)) {
    if (why != nullptr) *why = "ChannelTrackerOptions::back_lobe: " + inner;
    return false;
  }
  if (!array.IsValid(&inner)) {
    if (why != nullptr) *why = "ChannelTrackerOptions::array: " + inner;
    return false;
  }
  if (!(away_margin_rad >= 0.0 && away_margin_rad <= std::numbers::pi / 2.0)) {
    if (why != nullptr)
      *why = "ChannelTrackerOptions::away_margin_rad = " + std::to_string(away_margin_rad) +
             " must be in [0, pi/2] (pi/2: off)";
    return false;
  }
  if (!(reacquisition_search_back_s >= 0.0 && reacquisition_search_back_s <= 1e-3)) {
    if (why != nullptr)
      *why = "ChannelTrackerOptions::reacquisition_search_back_s = " +
             std::to_string(reacquisition_search_back_s) + " must be in [0, 1e-3] s";
    return false;
  }
  if (num_threads < 0) {
    if (why != nullptr)
      *why = "ChannelTrackerOptions::num_threads = " + std::to_string(num_threads) +
             " must be >= 0 (0: the OpenMP default)";
    return false;
  }
  return true;
}

ChannelTracker::ChannelTracker(const ChannelTrackerOptions& options,
                               const radio::RadioOptions& radio, const radio::BsArray& bs,
                               const radio::EgoArrayLayout& layout)
    : options_(options),
      trackers_{ArrayTracker(options.array, radio, bs, layout),
                ArrayTracker(options.array, radio, bs, layout),
                ArrayTracker(options.array, radio, bs, layout),
                ArrayTracker(options.array, radio, bs, layout)},
      layout_(layout),
      bs_position_world_m_(bs.position_world_m.head<2>()) {
  detail::requireValid(options, "ChannelTracker");
}

bool ChannelTracker::bsBehindArray(int a, const VehiclePoseEstimate& pose) const {
  const Eigen::Vector2d array_world_m =
      layout_.worldPosition(a, pose.position_world_m, pose.heading_rad).head<2>();
  const Eigen::Vector2d to_bs = bs_position_world_m_ - array_world_m;
  const double az = std::remainder(
      std::atan2(to_bs.y(), to_bs.x()) - layout_.worldBoresightAz(a, pose.heading_rad),
      2.0 * std::numbers::pi);
  return std::abs(az) > std::numbers::pi / 2.0 + options_.away_margin_rad;
}

int ChannelTracker::step(const radio::Measurements& measurements) {
  const auto start = std::chrono::steady_clock::now();
  // Which arrays have the BS behind them (no LOS through the body), decided before the arrays
  // step so that it does not depend on their order: only while an array facing the BS holds
  // the track, so that the pose it comes from stays good.
  std::array<bool, radio::kNumEgoArrays> behind{};
  bool held = false;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    behind[a] = pose_ && options_.array.away_search_interval_steps > 1 && bsBehindArray(a, *pose_);
    held |= !behind[a] && trackers_[a].holdsTrack();
  }
  for (int a = 0; a < radio::kNumEgoArrays; ++a) trackers_[a].setBsBehind(held && behind[a]);
  const int threads = options_.num_threads > 0 ? options_.num_threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (options_.parallel)
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    trackers_[a].step(measurements.arrays[a], measurements.sqrt_tx_power,
                      measurements.noise_variance_w);
  }
  // Copy-assignment reuses the copies' storage: no allocation once warm.
  for (int a = 0; a < radio::kNumEgoArrays; ++a) resolved_[a] = trackers_[a].estimate();
  // The timing the receiver last tracked, for the next re-acquisitions (its own windows).
  std::optional<double> earliest_rx_s;
  for (int a = 0; a < radio::kNumEgoArrays; ++a)
    if (trackers_[a].holdsTrack())
      earliest_rx_s = std::min(earliest_rx_s.value_or(std::numeric_limits<double>::infinity()),
                               trackers_[a].estimate().window_start_rx_s);
  if (earliest_rx_s) last_timing_rx_s_ = earliest_rx_s;
  back_lobe_paths_ = resolveBackLobes(layout_, options_.back_lobe, &resolved_);
  // The array for the later stages: largest estimated detected power (ties: lowest index).
  selected_array_ = -1;
  double best = 0.0;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const ArrayChannelEstimate& e = resolved_[a];
    if (e.status != FMompStatus::kOk) continue;
    const double power = e.detectedPower();
    if (power > best) {
      best = power;
      selected_array_ = a;
    }
  }
  last_step_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return selected_array_;
}

std::array<radio::BeamPlan, radio::kNumEgoArrays> ChannelTracker::nextBeamPlans() const {
  std::array<radio::BeamPlan, radio::kNumEgoArrays> plans;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) plans[a] = trackers_[a].nextBeamPlan();
  return plans;
}

std::array<radio::ReceiveWindow, radio::kNumEgoArrays> ChannelTracker::nextReceiveWindows() const {
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> windows;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    windows[a] = trackers_[a].nextReceiveWindow();
    if (windows[a].acquire && options_.reacquire_at_last_timing && last_timing_rx_s_)
      windows[a] = radio::ReceiveWindow::acquisitionFrom(*last_timing_rx_s_ -
                                                         options_.reacquisition_search_back_s);
  }
  return windows;
}

ArrayTrackerCounters ChannelTracker::counters() const {
  ArrayTrackerCounters sum;
  for (const ArrayTracker& t : trackers_) {
    sum.acquisitions += t.counters().acquisitions;
    sum.losses += t.counters().losses;
    sum.dominant_gone += t.counters().dominant_gone;
    sum.reacquisitions += t.counters().reacquisitions;
    sum.births += t.counters().births;
  }
  return sum;
}

void ChannelTracker::reset() {
  for (ArrayTracker& t : trackers_) t.reset();
  last_timing_rx_s_.reset();
  for (ArrayChannelEstimate& e : resolved_) e = ArrayChannelEstimate{};
  pose_.reset();
  back_lobe_paths_ = 0;
  selected_array_ = -1;
}

}  // namespace canyon::tracker
