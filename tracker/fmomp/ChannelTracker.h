#pragma once

#include <array>
#include <numbers>
#include <optional>
#include <string>

#include <Eigen/Core>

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
  /// The BS counts as behind an array (ArrayTracker::setBsBehind, its searches spaced by
  /// ArrayTrackerOptions::away_search_interval_steps) when the receiver's pose (setPose) puts
  /// its azimuth more than 90 deg + this from the array's boresight, and another array facing
  /// the BS holds a healthy track. rad, in [0, pi/2]; pi/2 turns it off.
  double away_margin_rad = 5.0 * std::numbers::pi / 180.0;
  /// Re-acquisition searches around the receiver's last tracked timing: lag 0 of an array's
  /// acquisition search this long before the earliest window start of the arrays that held a
  /// healthy track at the last step that any did (the four arrays share one clock). Without it
  /// the search starts where the BS's frame starts up to the initial clock error
  /// (RadioOptions::acquisition_search_start_s), which the clock's drift leaves behind: at 0.05
  /// ppm, 0.5 us after 10 s, and every path nearer than 150 m falls before the search.
  bool reacquire_at_last_timing = true;
  /// s, in [0, 1e-3]: 256 ns puts the last timing a quarter into a 1024-lag search of 1 ns (a
  /// LOS back from a blockage up to 77 m shorter than the path tracked is still found).
  double reacquisition_search_back_s = 256e-9;
  bool parallel = true;  ///< OpenMP across the four arrays
  int num_threads = 0;   ///< threads when parallel, >= 0 (0: the OpenMP default)

  bool IsValid(std::string* why) const;
};

/// The receiver's own estimate of the vehicle's pose (not the truth), world frame.
struct VehiclePoseEstimate {
  Eigen::Vector2d position_world_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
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
  /// The receiver's last pose estimate, for the next step()'s decisions (which arrays have the
  /// BS behind them); nullopt (also after reset()): none, every array searches as usual.
  void setPose(const std::optional<VehiclePoseEstimate>& pose) { pose_ = pose; }
  /// Whether the BS is behind the array, by the pose set before the last step().
  bool bsBehind(int array) const { return trackers_[array].bsBehind(); }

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
  /// The BS's azimuth from array `a` beyond 90 deg + away_margin_rad of its boresight at `pose`.
  bool bsBehindArray(int a, const VehiclePoseEstimate& pose) const;

  radio::EgoArrayLayout layout_;
  Eigen::Vector2d bs_position_world_m_;
  std::optional<VehiclePoseEstimate> pose_;
  /// The earliest window start of the arrays holding a healthy track at the last step that any
  /// did, on the receiver's clock (reacquire_at_last_timing).
  std::optional<double> last_timing_rx_s_;
  int back_lobe_paths_ = 0;
  int selected_array_ = -1;
  double last_step_ms_ = 0.0;
};

}  // namespace canyon::tracker
