#pragma once

#include <string>
#include <vector>

// Statistics of a driver's lane-keeping motion, computed the same way for the authors' recorded
// trajectories and for ours (docs/driver_model.md "Calibration"): the heading's wander about its
// own mean, its step-to-step change, its power spectrum, and the lateral wander. Each trajectory
// is taken about its own mean, so a constant heading or lane offset (a map's road direction, a
// car not on the lane centre) does not count as wander.
namespace canyon::cosim {

/// One trajectory's motion at a fixed step.
struct MotionTrace {
  std::string name;                 ///< where it came from (a folder), for tables
  double dt_s = 0.01;               ///< step
  std::vector<double> heading_rad;  ///< per step, continuous (not wrapped)
  std::vector<double> lateral_m;    ///< per step, across the road (any fixed origin)
};

/// Welch segments of the heading spectrum: 128 steps (1.28 s at 10 ms), Hann window, 50 %
/// overlap; a trajectory shorter than one segment adds no spectrum.
inline constexpr int kSpectrumSegment = 128;

struct MotionStatistics {
  int trajectories = 0;
  int steps = 0;
  double heading_change_p50_deg = 0.0;     ///< |heading(k+1) - heading(k)|, median
  double heading_deviation_p50_deg = 0.0;  ///< |heading - its trajectory's mean|
  double heading_deviation_p95_deg = 0.0;
  double heading_sd_deg = 0.0;  ///< sqrt of the mean within-trajectory variance
  /// Lag-1 autocorrelation of the heading changes: about -0.5 for heading jitter that does not
  /// accumulate, 0 for a random walk, > 0 for smooth steering.
  double heading_change_acf1 = 0.0;
  double lateral_deviation_p95_m = 0.0;  ///< |lateral - its trajectory's mean|
  /// One-sided Welch power spectral density of the heading about its mean, deg^2/Hz, averaged
  /// over all segments of all trajectories (trajectories must share dt).
  std::vector<double> psd_frequency_hz;
  std::vector<double> psd_deg2_per_hz;
  /// The spectrum's power in three bands, deg^2: slow wander, steering, step-to-step jitter.
  double band_low_deg2 = 0.0;   ///< [0.5, 2) Hz
  double band_mid_deg2 = 0.0;   ///< [2, 10) Hz
  double band_high_deg2 = 0.0;  ///< [10 Hz, Nyquist]
};

/// Statistics pooled over `traces` (percentiles over all steps of all traces). Throws
/// std::invalid_argument when there is no trace of at least 3 steps or the steps differ.
MotionStatistics motionStatistics(const std::vector<MotionTrace>& traces);

}  // namespace canyon::cosim
