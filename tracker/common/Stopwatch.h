#pragma once

#include <chrono>

// Wall time of the stages (summary.json's timing_ms_per_step; steady clock, milliseconds). In
// tracker/, the lowest library that times a stage, so the loop and the receiver share it.
namespace canyon::tracker {

/// Milliseconds from `t0` to now.
inline double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace canyon::tracker
