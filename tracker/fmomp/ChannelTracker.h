#pragma once

#include <array>
#include <string>

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "tracker/fmomp/ArrayTracker.h"
#include "tracker/fmomp/BackLobeResolver.h"
#include "tracker/fmomp/ChannelEstimate.h"

// Channel tracking of the ego's four roof arrays at every step: one ArrayTracker (F-MOMP) per
// array, run in parallel across arrays with OpenMP (each array's computation is sequential and
// independent of the others, so the results do not depend on the thread count), and the choice
// of the array the later stages (localisation) use: the one of largest estimated detected power
// (sum of |alpha|^2 of its detected paths). Consumes measurements only.
namespace canyon::tracker {

struct ChannelTrackerOptions {
  ArrayTrackerOptions array;
  /// Mirroring of paths received through an array's back lobe (BackLobeResolver.h).
  BackLobeOptions back_lobe;
  bool parallel = true;  ///< OpenMP across the four arrays
  int num_threads = 0;   ///< threads when parallel, >= 0 (0: the OpenMP default)

  bool IsValid(std::string* why) const;
};

class ChannelTracker {
 public:
  /// `options` and `radio` must be valid (asserted).
  ChannelTracker(const ChannelTrackerOptions& options, const radio::RadioOptions& radio,
                 const radio::BsArray& bs = {}, const radio::EgoArrayLayout& layout = {});

  /// One step of the four arrays from their measurements (taken with nextBeamPlans() and
  /// nextReceiveWindows() of the previous step). Returns the selected array (-1: none has a
  /// detected path).
  int step(const radio::Measurements& measurements);

  /// The array's estimate with back-lobe images mirrored (tracker(array).estimate() is F-MOMP's
  /// raw output).
  const ArrayChannelEstimate& estimate(int array) const { return resolved_[array]; }
  /// Paths mirrored as back-lobe images at the last step.
  int backLobePaths() const { return back_lobe_paths_; }
  const ArrayTracker& tracker(int array) const { return trackers_[array]; }
  /// The array of largest estimated detected power at the last step, -1 when none.
  int selectedArray() const { return selected_array_; }
  std::array<radio::BeamPlan, radio::kNumEgoArrays> nextBeamPlans() const;
  std::array<radio::ReceiveWindow, radio::kNumEgoArrays> nextReceiveWindows() const;
  /// Wall time of the last step(), ms.
  double lastStepTime_ms() const { return last_step_ms_; }
  /// Sum of the four arrays' counters.
  ArrayTrackerCounters counters() const;
  void reset();

 private:
  ChannelTrackerOptions options_;
  std::array<ArrayTracker, radio::kNumEgoArrays> trackers_;
  std::array<ArrayChannelEstimate, radio::kNumEgoArrays> resolved_;
  radio::EgoArrayLayout layout_;
  int back_lobe_paths_ = 0;
  int selected_array_ = -1;
  double last_step_ms_ = 0.0;
};

}  // namespace canyon::tracker
