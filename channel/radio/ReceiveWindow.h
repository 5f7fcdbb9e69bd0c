#pragma once

#include <cmath>
#include <limits>

// Where the receiver's N_d-tap window starts, on the receiver's own clock. A receiver decision,
// like the beams: at acquisition the front end's coarse timing synchronisation searches the
// acquisition signal over a longer window, detects the first arrival with a threshold set from
// the noise statistics (AcquisitionDetector.h) and places the window
// `RadioOptions::timing_guard_s` before it, rounded down to a sample of its clock (a miss: no
// timing, nothing measured, search again); while tracking, the tracker moves it from its own
// estimates (it knows where it put the window). RadioOptions::acquisition_timing =
// kTrueForEvaluation puts it before the true first arrival instead (evaluation only). Tap d of
// array a then samples true time start_rx_s + d T_s - clock_error, so a path of true time of
// arrival t lies at
//   tau = t - t_off,  t_off = start_rx_s - clock_error        (eq. chan_mod)
// inside the window, and the tracker's pseudo time of arrival tau + start_rx_s = t + clock_error
// carries one unknown, the vehicle's clock error, common to the four arrays.
namespace canyon::radio {

struct ReceiveWindow {
  /// True: coarse synchronisation on this step's signal (initial access, reacquisition).
  bool acquire = true;
  /// Start of tap 0 on the receiver's clock, s; used when `acquire` is false.
  double start_rx_s = 0.0;
  /// With `acquire`: lag 0 of the acquisition search on the receiver's clock, s; NaN: the
  /// radio's RadioOptions::acquisition_search_start_s (where the BS's frame starts up to the
  /// clock error: initial access). A re-acquisition searches around the timing the receiver
  /// last tracked, which its drifting clock has moved away from the frame's start.
  double search_start_rx_s = std::numeric_limits<double>::quiet_NaN();

  static ReceiveWindow acquisition() { return {}; }
  /// An acquisition whose search starts at `search_start_rx_s` on the receiver's clock.
  static ReceiveWindow acquisitionFrom(double search_start_rx_s) {
    return {true, 0.0, search_start_rx_s};
  }
  static ReceiveWindow at(double start_rx_s) {
    return {false, start_rx_s, std::numeric_limits<double>::quiet_NaN()};
  }
  /// A window that puts a path estimated at `estimated_delay_in_window_s` (in the previous
  /// window, which started at `previous_start_rx_s`) `guard_s` after the new start, rounded
  /// down to a sample of the receiver's clock.
  static ReceiveWindow following(double previous_start_rx_s, double estimated_delay_in_window_s,
                                 double guard_s, double sample_period_s) {
    const double start = previous_start_rx_s + estimated_delay_in_window_s - guard_s;
    return {false, std::floor(start / sample_period_s) * sample_period_s,
            std::numeric_limits<double>::quiet_NaN()};
  }
};

}  // namespace canyon::radio
