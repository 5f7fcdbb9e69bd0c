#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/BeamPlan.h"
#include "channel/radio/Measurements.h"
#include "channel/radio/RadioOptions.h"
#include "channel/radio/ReceiveWindow.h"
#include "tracker/fmomp/ChannelEstimate.h"
#include "tracker/fmomp/FMomp.h"

// Channel tracking of one ego array across steps: F-MOMP initialised from the previous step's
// supports, acquisition without prior at the start and whenever the track is lost, births of
// new paths into dead slots, and the receiver decisions for the next step (the beam plan and
// the receive window). Consumes measurements only (docs/fmomp.md, "Tracking and acquisition").
namespace canyon::tracker {

struct ArrayTrackerOptions {
  FMompOptions fmomp;
  radio::TrackingBeamOptions beams;
  /// Loss, unexplained energy: the residual after the N_est paths exceeds this many times its
  /// noise expectation M Q N_s sigma^2 ... (>= 1)
  double loss_residual_noise_ratio = 4.0;
  /// ... and this fraction of the measured energy, (0, 1].
  double loss_residual_fraction = 0.5;
  /// The dominant (LOS) path is gone when the previous step's strongest path, followed through
  /// its slot, is not detected or its |alpha|^2 fell by more than this (below its power before
  /// the fade, while fading); the power is lost when no detected path is left within this of
  /// that power or of the reference power. dB, > 0. A gone dominant path starts the degraded
  /// state (probes); only lost power also counts as a loss and re-acquires: after a swap
  /// between paths of comparable power the others hold the track.
  double los_drop_db = 10.0;
  /// A fade is confirmed as a loss only when the dominant path stays lost (above), or the
  /// residual unexplained (loss_residual_*), on this many consecutive steps, >= 1 (1: at once).
  /// Until then the tracker coasts: the faded path keeps its prior and its beams, and nothing is
  /// re-acquired. On the authors' ds1 (Wireless InSite, diffuse scattering) an array's strongest
  /// path changes by more than 10 dB from one 10 ms step to the next on 14.5 % of steps, while a
  /// blockage by a vehicle lasts 100 ms or more: 3 steps (30 ms) separates the two.
  int fade_confirm_steps = 3;
  /// The dominant path counts as back (end of the degraded state) when a path found after the
  /// loss has |alpha|^2 within this of the lost path's, dB, >= 0.
  double los_recover_db = 4.0;
  /// Weight of the newest step in the reference power (an exponential average of the
  /// strongest detected |alpha|^2 while healthy), (0, 1].
  double reference_smoothing = 0.2;
  /// While the dominant path is lost (degraded): probe every this many steps, >= 1 (a step
  /// measured with the initial-access beams, where the tracked paths keep their priors and one
  /// slot is searched) ...
  int degraded_reacquire_interval_steps = 5;
  /// ... doubling after every probe that did not end the degraded state, up to this many
  /// steps (>= the interval): an array that stays degraded (e.g. facing away from the BS) costs
  /// a search every this many steps instead of every few.
  int degraded_reacquire_max_interval_steps = 5;
  /// ... until a path found after the loss is within los_recover_db of the lost one, or for at
  /// most this many steps, after which the current level becomes the reference, >= 1.
  int degraded_timeout_steps = 300;
  /// M of the probes' initial-access plan; 0: the tracking M. >= 0.
  int probe_measurements = 0;
  /// Slots without a detected path are filled by the full-dictionary search (path birth) every
  /// this many steps, one slot per birth step; the others keep tracking their last support.
  /// >= 0 (0: never).
  int birth_interval_steps = 20;
  /// An acquisition that detects nothing (e.g. an array facing away from the BS) is retried
  /// after this many steps, doubled after every further failure up to
  /// acquisition_retry_max_steps; in between the array asks not to be measured (empty plan).
  /// >= 1 each, max >= interval.
  int acquisition_retry_interval_steps = 10;
  int acquisition_retry_max_steps = 80;
  /// While the BS is behind the array (setBsBehind: the receiver's own pose puts it outside the
  /// array's half-space, where the car's body blocks the LOS) the array has no LOS to look for:
  /// probes, path births and the acquisition after a lost track come at most every this many
  /// measured steps (the lost track waits that many steps unmeasured), while its tracked paths
  /// are still measured every step. >= 1 (1: off, ChannelTracker never sets the flag).
  int away_search_interval_steps = 20;
  /// The window follows the earliest detected path: it moves (whole samples,
  /// ReceiveWindow::following) when that path's delay in the window leaves
  /// [guard - tolerance, guard + T_s + tolerance], guard = RadioOptions::timing_guard_s; s, >= 0.
  double window_tolerance_s = 0.5e-9;

  bool IsValid(std::string* why) const;
};

struct ArrayTrackerCounters {
  int acquisitions = 0;  ///< acquisition steps (the first one included)
  int losses = 0;        ///< tracks declared lost (any trigger; the next step acquires)
  /// Dominant paths gone (a loss, or a swap to a comparable path): degraded states entered.
  int dominant_gone = 0;
  int reacquisitions = 0;  ///< acquisition steps after the first
  int births = 0;          ///< searched slots that produced a detected path while tracking
};

class ArrayTracker {
 public:
  /// `options` and `radio` must be valid (asserted).
  ArrayTracker(const ArrayTrackerOptions& options, const radio::RadioOptions& radio,
               const radio::BsArray& bs = {}, const radio::EgoArrayLayout& layout = {});

  /// Estimates from this step's measurements of the array (taken with the previous step's
  /// nextBeamPlan() and nextReceiveWindow()), then plans the next step. Measurements with
  /// M = 0 leave the state and the plan unchanged.
  const ArrayChannelEstimate& step(const radio::ArrayMeasurements& measurements,
                                   double sqrt_tx_power, double noise_variance_w);

  const ArrayChannelEstimate& estimate() const { return estimate_; }
  /// The beams to measure with at the next step: the initial-access plan (M =
  /// acquisition measurements) when acquiring, else BeamPlan::tracking of the detected paths.
  const radio::BeamPlan& nextBeamPlan() const { return next_plan_; }
  const radio::ReceiveWindow& nextReceiveWindow() const { return next_window_; }
  /// True when the next step is an acquisition (no prior).
  bool acquiring() const { return acquire_next_; }
  /// True when the next step is a probe (initial-access beams, priors kept).
  bool probing() const { return probe_next_; }
  /// True while the dominant path is lost and re-acquisitions are scheduled.
  bool degraded() const { return degraded_steps_ >= 0; }
  /// True while waiting to retry a failed acquisition (the next plan is empty).
  bool idle() const { return idle_steps_ > 0; }
  const ArrayTrackerCounters& counters() const { return counters_; }
  /// True while the array holds a healthy track (tracking, not acquiring, degraded or idle).
  bool holdsTrack() const { return has_track_ && !acquire_next_ && !degraded() && !idle(); }
  /// Whether the BS is behind the array for the decisions of the next step() (the receiver's
  /// own pose, ChannelTracker::setPose); false after reset().
  void setBsBehind(bool behind) { bs_behind_ = behind; }
  bool bsBehind() const { return bs_behind_; }
  /// Forget the track: the next step acquires.
  void reset();

  const FMomp& fmomp() const { return fmomp_; }

 private:
  void planNext(double sample_period_s);
  /// Measured steps until the last search is away_search_interval_steps old, >= 0.
  int awaySearchWait() const;

  ArrayTrackerOptions options_;
  radio::RadioOptions radio_;
  radio::UraShape bs_shape_;
  radio::UraShape ego_shape_;
  int tracking_measurements_;
  int acquisition_measurements_;
  int probe_measurements_;
  FMomp fmomp_;
  ArrayChannelEstimate estimate_;
  std::array<PathPrior, kMaxFMompPaths> priors_{};
  bool acquire_next_ = true;
  bool has_track_ = false;
  bool has_reference_ = false;
  double reference_power_ = 0.0;
  double lost_power_ = 0.0;  ///< the dominant path's |alpha|^2 before it was lost
  int degraded_steps_ = -1;
  int next_probe_step_ = 0;  ///< degraded step of the next probe
  int probe_interval_ = 0;   ///< current probe interval (backoff)
  int steps_since_birth_search_ = 0;
  int idle_steps_ = 0;
  int retry_interval_ = 0;  ///< current acquisition retry interval (backoff)
  bool probe_next_ = false;
  bool bs_behind_ = false;
  std::int64_t last_search_step_ = 0;  ///< measured step of the last acquisition or probe
  std::int64_t step_count_ = 0;        ///< measured steps so far
  std::int64_t onset_step_ = 0;        ///< step of the acquisition after the dominant path's loss
  /// Per row of estimate_: the step its track was born (found by the search).
  std::array<std::int64_t, kMaxFMompPaths> born_step_{};
  /// Per row of estimate_: the last step its track was detected (coasting beams).
  std::array<std::int64_t, kMaxFMompPaths> detected_step_{};
  int fade_steps_ = 0;       ///< consecutive faded steps, 0 when healthy
  int fade_row_ = 0;         ///< row of estimate_ holding the followed dominant path
  double fade_power_ = 0.0;  ///< the dominant path's |alpha|^2 before the fade
  ArrayTrackerCounters counters_;
  radio::BeamPlan next_plan_;
  radio::ReceiveWindow next_window_ = radio::ReceiveWindow::acquisition();
};

}  // namespace canyon::tracker
