#include "tracker/fmomp/ArrayTracker.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "tracker/common/OptionCheck.h"

namespace canyon::tracker {
namespace {

bool fail(std::string* why, const char* field, double value, const char* range) {
  return detail::failOption(why, "ArrayTrackerOptions", field, value, range);
}

}  // namespace

bool ArrayTrackerOptions::IsValid(std::string* why) const {
  std::string inner;
  if (!fmomp.IsValid(&inner)) {
    if (why != nullptr) *why = "ArrayTrackerOptions::fmomp: " + inner;
    return false;
  }
  if (!beams.IsValid(&inner)) {
    if (why != nullptr) *why = "ArrayTrackerOptions::beams: " + inner;
    return false;
  }
  if (!(std::isfinite(loss_residual_noise_ratio) && loss_residual_noise_ratio >= 1.0))
    return fail(why, "loss_residual_noise_ratio", loss_residual_noise_ratio, "finite and >= 1");
  if (!(loss_residual_fraction > 0.0 && loss_residual_fraction <= 1.0))
    return fail(why, "loss_residual_fraction", loss_residual_fraction, "in (0, 1]");
  if (!(std::isfinite(los_drop_db) && los_drop_db > 0.0))
    return fail(why, "los_drop_db", los_drop_db, "finite and > 0 (dB)");
  if (!(std::isfinite(los_recover_db) && los_recover_db >= 0.0))
    return fail(why, "los_recover_db", los_recover_db, "finite and >= 0 (dB)");
  if (!(reference_smoothing > 0.0 && reference_smoothing <= 1.0))
    return fail(why, "reference_smoothing", reference_smoothing, "in (0, 1]");
  if (degraded_reacquire_interval_steps < 1)
    return fail(why, "degraded_reacquire_interval_steps", degraded_reacquire_interval_steps,
                ">= 1");
  if (degraded_reacquire_max_interval_steps < degraded_reacquire_interval_steps)
    return fail(why, "degraded_reacquire_max_interval_steps", degraded_reacquire_max_interval_steps,
                ">= degraded_reacquire_interval_steps");
  if (fade_confirm_steps < 1)
    return fail(why, "fade_confirm_steps", fade_confirm_steps, ">= 1 (1: no coasting)");
  if (degraded_timeout_steps < 1)
    return fail(why, "degraded_timeout_steps", degraded_timeout_steps, ">= 1");
  if (birth_interval_steps < 0)
    return fail(why, "birth_interval_steps", birth_interval_steps, ">= 0 (0: never)");
  if (acquisition_retry_interval_steps < 1)
    return fail(why, "acquisition_retry_interval_steps", acquisition_retry_interval_steps, ">= 1");
  if (acquisition_retry_max_steps < acquisition_retry_interval_steps)
    return fail(why, "acquisition_retry_max_steps", acquisition_retry_max_steps,
                ">= acquisition_retry_interval_steps");
  if (probe_measurements < 0)
    return fail(why, "probe_measurements", probe_measurements, ">= 0 (0: tracking M)");
  if (away_search_interval_steps < 1)
    return fail(why, "away_search_interval_steps", away_search_interval_steps,
                ">= 1 (1: off)");
  if (!(std::isfinite(window_tolerance_s) && window_tolerance_s >= 0.0))
    return fail(why, "window_tolerance_s", window_tolerance_s, "finite and >= 0 (s)");
  return true;
}

ArrayTracker::ArrayTracker(const ArrayTrackerOptions& options, const radio::RadioOptions& radio,
                           const radio::BsArray& bs, const radio::EgoArrayLayout& layout)
    : options_(options),
      radio_(radio),
      bs_shape_(bs.shape),
      ego_shape_(layout.shape),
      tracking_measurements_(options.fmomp.tracking_measurements > 0
                                 ? options.fmomp.tracking_measurements
                                 : radio.num_measurements),
      acquisition_measurements_(options.fmomp.acquisition_measurements > 0
                                    ? options.fmomp.acquisition_measurements
                                    : radio.num_measurements_acquisition),
      probe_measurements_(options.probe_measurements > 0 ? options.probe_measurements
                                                         : tracking_measurements_),
      fmomp_(options.fmomp, radio, bs.shape, layout.shape) {
  detail::requireValid(options, "ArrayTracker");
  reset();
}

void ArrayTracker::reset() {
  acquire_next_ = true;
  has_track_ = false;
  degraded_steps_ = -1;
  steps_since_birth_search_ = 0;
  idle_steps_ = 0;
  retry_interval_ = 0;
  probe_next_ = false;
  bs_behind_ = false;
  last_search_step_ = 0;
  born_step_.fill(0);
  detected_step_.fill(0);
  fade_steps_ = 0;
  fade_power_ = 0.0;
  for (PathPrior& p : priors_) p = PathPrior{};
  planNext(radio_.sample_period_s);
}

const ArrayChannelEstimate& ArrayTracker::step(const radio::ArrayMeasurements& meas,
                                               double sqrt_tx_power, double noise_variance_w) {
  if (meas.num_measurements == 0) {
    estimate_.status = FMompStatus::kNoMeasurements;
    estimate_.num_detected = 0;
    for (PathEstimate& p : estimate_.paths) p.detected = false;
    if (idle_steps_ > 0 && --idle_steps_ == 0) planNext(radio_.sample_period_s);
    return estimate_;
  }
  idle_steps_ = 0;
  ++step_count_;
  const int n_est = options_.fmomp.num_paths;
  const bool acquisition = acquire_next_ || !has_track_;
  const bool probe = !acquisition && probe_next_;
  // Priors: the previous supports, delays moved to this step's window (whole samples, so whole
  // grid steps). Slots without a detected path keep their last support, except that on birth
  // steps and probe steps one of them (the first; on a probe with every slot detected, the
  // weakest) is filled by the full-dictionary search.
  const int birth_interval =
      bs_behind_ ? std::max(options_.birth_interval_steps, options_.away_search_interval_steps)
                 : options_.birth_interval_steps;
  const bool birth_step = probe || (options_.birth_interval_steps > 0 &&
                                    steps_since_birth_search_ + 1 >= birth_interval);
  const FMompGrid& grid = fmomp_.grid();
  const int shift = static_cast<int>(
      std::lround((estimate_.window_start_rx_s - meas.window_start_rx_s) / grid.delayStep_s()));
  const int rows = std::min(n_est, static_cast<int>(estimate_.paths.size()));
  int birth_slot = -1;
  if (!acquisition && birth_step) {
    for (int n = 0; n < rows && birth_slot < 0; ++n) {
      if (!estimate_.paths[n].detected) birth_slot = n;
    }
    if (birth_slot < 0 && probe) birth_slot = n_est - 1;
  }
  for (int n = 0; n < n_est; ++n) {
    PathPrior& prior = priors_[n];
    prior.valid = !acquisition && n < rows && n != birth_slot;
    if (!prior.valid) continue;
    prior.support = estimate_.paths[n].support;
    prior.support[kDelay] += shift;
  }
  steps_since_birth_search_ = birth_slot >= 0 ? 0 : steps_since_birth_search_ + 1;

  // The dominant path of the previous step (row 0: detected rows come first, by power).
  const double previous_strongest =
      !acquisition && !estimate_.paths.empty() && estimate_.paths[0].detected
          ? std::norm(estimate_.paths[0].gain)
          : 0.0;
  const std::array<std::int64_t, kMaxFMompPaths> previous_born = born_step_;
  const std::array<std::int64_t, kMaxFMompPaths> previous_detected = detected_step_;
  // The followed dominant path (row 0 when healthy, the row its track moved to while fading)
  // and the power the fade tests compare with (before the fade while fading).
  const int followed_row = fade_steps_ > 0 ? fade_row_ : 0;
  const double dominant_power = fade_steps_ > 0 ? fade_power_ : previous_strongest;

  fmomp_.estimate(meas, sqrt_tx_power, noise_variance_w,
                  std::span<const PathPrior>(priors_.data(), n_est), &estimate_);
  // Follow the tracks: a row found by the search is born now, a tracked one keeps the birth
  // step of its slot.
  for (int i = 0; i < n_est; ++i) {
    const PathEstimate& p = estimate_.paths[i];
    const bool new_track = p.origin == PathOrigin::kSearched || p.slot < 0;
    born_step_[i] = new_track ? step_count_ : previous_born[p.slot];
    detected_step_[i] = p.detected ? step_count_ : new_track ? 0 : previous_detected[p.slot];
  }
  if (acquisition || probe) last_search_step_ = step_count_;
  if (acquisition) {
    ++counters_.acquisitions;
    if (counters_.acquisitions > 1) ++counters_.reacquisitions;
  } else {
    for (const PathEstimate& p : estimate_.paths) {
      if (p.detected && p.origin == PathOrigin::kSearched) ++counters_.births;
    }
  }

  // Track health.
  const double drop = std::pow(10.0, -options_.los_drop_db / 10.0);
  const double recover = std::pow(10.0, -options_.los_recover_db / 10.0);
  const double strongest = estimate_.strongestPower();
  // The dominant path followed through its slot is gone (undetected or los_drop_db down) ...
  bool dominant_gone = false;
  int dominant_row = -1;
  if (dominant_power > 0.0) {
    dominant_gone = true;
    for (int i = 0; i < n_est; ++i) {
      const PathEstimate& p = estimate_.paths[i];
      if (p.slot != followed_row || p.origin == PathOrigin::kSearched) continue;
      dominant_row = i;
      dominant_gone = !p.detected || std::norm(p.gain) < drop * dominant_power;
    }
  }
  // ... and the power is lost when no detected path is left within los_drop_db of it (or of
  // the reference). A gone dominant path with a comparable one left is a swap, not a loss.
  const bool power_lost = (dominant_power > 0.0 && strongest < drop * dominant_power) ||
                          (has_reference_ && strongest < drop * reference_power_);
  const bool unexplained =
      estimate_.residual_energy > options_.loss_residual_noise_ratio * estimate_.noise_energy &&
      estimate_.residual_energy > options_.loss_residual_fraction * estimate_.measured_energy;
  const double w = options_.reference_smoothing;
  acquire_next_ = false;
  probe_next_ = false;
  // A fade (either trigger) becomes a loss once it lasted fade_confirm_steps steps; until then
  // the tracker coasts: priors and beams kept, the reference frozen.
  const bool fading = !acquisition && degraded_steps_ < 0 && estimate_.num_detected > 0 &&
                      (unexplained || power_lost || dominant_gone);
  if (fading && fade_steps_ + 1 < options_.fade_confirm_steps) {
    if (fade_steps_ == 0) fade_power_ = previous_strongest;
    ++fade_steps_;
    if (dominant_row >= 0) fade_row_ = dominant_row;
    has_track_ = true;
    retry_interval_ = 0;
    planNext(radio_.sample_period_s);
    return estimate_;
  }
  fade_steps_ = 0;
  if (estimate_.num_detected == 0 || unexplained) {
    if (has_track_) ++counters_.losses;
    // A failed acquisition waits before retrying; a lost track re-acquires at once.
    if (acquisition && estimate_.num_detected == 0) {
      retry_interval_ = retry_interval_ == 0
                            ? options_.acquisition_retry_interval_steps
                            : std::min(2 * retry_interval_, options_.acquisition_retry_max_steps);
      idle_steps_ = retry_interval_;
    }
    has_track_ = false;
    acquire_next_ = true;
    degraded_steps_ = -1;
    // With the BS behind the array there is no LOS to re-acquire: wait, unmeasured, until the
    // last search is away_search_interval_steps old.
    if (bs_behind_ && idle_steps_ == 0) idle_steps_ = awaySearchWait();
  } else if (degraded_steps_ >= 0) {
    has_track_ = true;
    retry_interval_ = 0;
    ++degraded_steps_;
    if (acquisition && degraded_steps_ == 1) onset_step_ = step_count_;
    // Back when a path born after the onset's acquisition is about as strong as the lost one.
    bool back = false;
    for (int i = 0; i < n_est; ++i) {
      const PathEstimate& p = estimate_.paths[i];
      back |=
          p.detected && born_step_[i] > onset_step_ && std::norm(p.gain) >= recover * lost_power_;
    }
    if (back || degraded_steps_ >= options_.degraded_timeout_steps) {
      degraded_steps_ = -1;
      reference_power_ = strongest;
    } else {
      probe_next_ = degraded_steps_ >= next_probe_step_ && (!bs_behind_ || awaySearchWait() == 0);
      if (probe_next_) {
        next_probe_step_ += probe_interval_;
        probe_interval_ =
            std::min(2 * probe_interval_, options_.degraded_reacquire_max_interval_steps);
      }
    }
  } else {
    has_track_ = true;
    retry_interval_ = 0;
    if (power_lost || dominant_gone) {
      // The dominant (LOS) path vanished, e.g. blocked: probe the whole sector every few steps
      // until a path about as strong appears. With no comparable path left the track is lost
      // and the next step acquires without prior; after a swap the other paths hold the track.
      if (power_lost) ++counters_.losses;
      ++counters_.dominant_gone;
      lost_power_ = std::max(dominant_power, has_reference_ ? reference_power_ : 0.0);
      degraded_steps_ = 0;
      next_probe_step_ = options_.degraded_reacquire_interval_steps;
      probe_interval_ =
          std::min(2 * next_probe_step_, options_.degraded_reacquire_max_interval_steps);
      onset_step_ = step_count_;
      // With the BS behind the array the lost power was not a LOS to find again: the weaker
      // paths left keep being tracked, and the probes (away_search_interval_steps apart) look
      // for more.
      acquire_next_ = power_lost && !bs_behind_;
    } else {
      reference_power_ = has_reference_ ? (1.0 - w) * reference_power_ + w * strongest : strongest;
      has_reference_ = true;
    }
  }
  planNext(radio_.sample_period_s);
  return estimate_;
}

int ArrayTracker::awaySearchWait() const {
  const std::int64_t since = step_count_ - last_search_step_;
  return static_cast<int>(std::max<std::int64_t>(0, options_.away_search_interval_steps - since));
}

void ArrayTracker::planNext(double sample_period_s) {
  if (idle_steps_ > 0) {
    next_plan_ = radio::BeamPlan();  // not measured while waiting
    next_window_ = radio::ReceiveWindow::acquisition();
    return;
  }
  if (acquire_next_ || !has_track_) {
    next_plan_ = radio::BeamPlan::initialAccess(acquisition_measurements_, radio_.num_streams,
                                                bs_shape_, ego_shape_, options_.fmomp.sector);
    next_window_ = radio::ReceiveWindow::acquisition();
    return;
  }
  if (probe_next_) {
    // The initial-access beams with the tracking window: tracked slots keep their priors.
    next_plan_ = radio::BeamPlan::initialAccess(probe_measurements_, radio_.num_streams, bs_shape_,
                                                ego_shape_, options_.fmomp.sector);
    next_window_ = radio::ReceiveWindow::at(estimate_.window_start_rx_s);
    return;
  }
  // Beams on the detected paths, strongest first (BeamPlan::tracking).
  std::vector<radio::PathDirections> directions;
  double earliest_s = std::numeric_limits<double>::infinity();
  for (const PathEstimate& p : estimate_.paths) {
    if (!p.detected) continue;
    directions.push_back({p.aod_local, p.aoa_local});
    earliest_s = std::min(earliest_s, p.delay_in_window_s);
  }
  // Coasting tracks (detected within the last fade_confirm_steps steps) keep beams, after the
  // detected ones, so that a path back from a fade is measured where it was.
  for (int i = 0; i < static_cast<int>(estimate_.paths.size()); ++i) {
    const PathEstimate& p = estimate_.paths[i];
    if (p.detected || i >= kMaxFMompPaths || detected_step_[i] == 0 ||
        step_count_ - detected_step_[i] >= options_.fade_confirm_steps)
      continue;
    directions.push_back({p.aod_local, p.aoa_local});
  }
  next_plan_ = radio::BeamPlan::tracking(directions, tracking_measurements_, radio_.num_streams,
                                         bs_shape_, ego_shape_, options_.beams);
  // The window follows the earliest detected path.
  const double guard = radio_.timing_guard_s;
  const double tol = options_.window_tolerance_s;
  const double start = estimate_.window_start_rx_s;
  if (earliest_s < guard - tol || earliest_s > guard + sample_period_s + tol) {
    next_window_ = radio::ReceiveWindow::following(start, earliest_s, guard, sample_period_s);
  } else {
    next_window_ = radio::ReceiveWindow::at(start);
  }
}

}  // namespace canyon::tracker
