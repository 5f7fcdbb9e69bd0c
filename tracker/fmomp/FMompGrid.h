#pragma once

#include <array>

#include "channel/radio/RadioOptions.h"
#include "channel/radio/Ura.h"
#include "tracker/fmomp/FMompOptions.h"

// The five full dictionaries of F-MOMP (paper Sec. III-A) as integer grids:
//   Psi_1 = A_d      delay atoms p(t_j) = [f_p(d T_s - t_j)]_d,   t_j = j dt,
//   Psi_2 = A_t^par  BS horizontal atoms a(v_j),  Psi_3 = A_t^perp  BS vertical atoms a(u_j),
//   Psi_4 = A_r^par  ego horizontal atoms a(v_j), Psi_5 = A_r^perp  ego vertical atoms a(u_j),
// with one angle step da for all four angle grids:
//   u_j = sin(j da)   (elevation j da exactly),
//   v_j = sin(j da)   (azimuth j da at elevation 0).
// The grids are separable in spatial frequency, as the paper's Kronecker dictionary requires
// (Psi = A_d (x) (conj(A_t^par (x) A_t^perp)) (x) (A_r^par (x) A_r^perp)): atom (j_h, j_v) is
// a(v_{j_h}) (x) a(u_{j_v}), whose direction is el = j_v da, az = asin(v_{j_h} / cos el). Its
// azimuth step is therefore da / cos(el) at broadside (0.25 deg / cos(el)), growing towards
// endfire as asin does. A support j = (j_1, ..., j_5) indexes the five grids; delays are
// measured from the start of the receiver's window.
namespace canyon::tracker {

enum Dim : int { kDelay = 0, kAodAz = 1, kAodEl = 2, kAoaAz = 3, kAoaEl = 4 };
inline constexpr int kNumDims = 5;

/// j = (j_1, ..., j_5): indices into the five full dictionaries (paper's bold j).
using Support = std::array<int, kNumDims>;

class FMompGrid {
 public:
  /// `options` and `radio` must be valid.
  FMompGrid(const FMompOptions& options, const radio::RadioOptions& radio);

  double delayStep_s() const { return delay_step_s_; }
  double angleStep_rad() const { return angle_step_rad_; }
  /// T_s / dt, an integer (window moves shift delay indices by multiples of it).
  int delayStepsPerSample() const { return steps_per_sample_; }

  /// Index range [lo, hi] of full dictionary `dim`.
  int lo(int dim) const { return lo_[dim]; }
  int hi(int dim) const { return hi_[dim]; }
  int size(int dim) const { return hi_[dim] - lo_[dim] + 1; }
  bool contains(const Support& j) const;
  int clampIndex(int dim, int j) const;
  Support clamp(const Support& j) const;

  /// t_{j_1}, s from the window start.
  double delay_s(int j1) const { return j1 * delay_step_s_; }
  /// Spatial frequency sin(j da) of angle atom j (horizontal or vertical).
  double spatialFrequency(int j) const;
  /// Local directions of a support: AoD at the BS (j_2, j_3) and AoA at the ego array (j_4,
  /// j_5), front half-space (|az| <= pi/2).
  radio::Direction aodDirection(const Support& j) const;
  radio::Direction aoaDirection(const Support& j) const;

  /// Nearest grid index (unclamped) of a delay in the window.
  int nearestDelayIndex(double delay_s) const;
  /// Nearest grid index (unclamped) of a spatial frequency: round(asin(f) / da).
  int nearestAngleIndex(double spatial_frequency) const;
  /// Fractional indices, for scoring off-grid estimates in grid units.
  double fractionalDelayIndex(double delay_s) const { return delay_s / delay_step_s_; }
  double fractionalAngleIndex(double spatial_frequency) const;
  /// The clamped support nearest to a delay (in the window) and two local directions.
  Support nearestSupport(double delay_s, const radio::Direction& aod_local,
                         const radio::Direction& aoa_local) const;

 private:
  double delay_step_s_;
  double angle_step_rad_;
  int steps_per_sample_;
  Support lo_{};
  Support hi_{};
};

}  // namespace canyon::tracker
