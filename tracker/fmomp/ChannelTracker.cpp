#include "tracker/fmomp/ChannelTracker.h"
#include "tracker/common/OptionCheck.h"

#include <cassert>
#include <chrono>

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
      layout_(layout) {
  detail::requireValid(options, "ChannelTracker");
}

int ChannelTracker::step(const radio::Measurements& measurements) {
  const auto start = std::chrono::steady_clock::now();
  const int threads = options_.num_threads > 0 ? options_.num_threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (options_.parallel)
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    trackers_[a].step(measurements.arrays[a], measurements.sqrt_tx_power,
                      measurements.noise_variance_w);
  }
  // Copy-assignment reuses the copies' storage: no allocation once warm.
  for (int a = 0; a < radio::kNumEgoArrays; ++a) resolved_[a] = trackers_[a].estimate();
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
  for (int a = 0; a < radio::kNumEgoArrays; ++a) windows[a] = trackers_[a].nextReceiveWindow();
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
  for (ArrayChannelEstimate& e : resolved_) e = ArrayChannelEstimate{};
  back_lobe_paths_ = 0;
  selected_array_ = -1;
}

}  // namespace canyon::tracker
