#pragma once

#include <array>
#include <string>

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Constants.h"
#include "tracker/ChannelEstimate.h"

// A planar array cannot tell a path arriving at local azimuth az from one at pi - az (the
// steering vector depends on sin(az) only): F-MOMP's dictionaries cover the front half-space
// and a path from behind the array, received through the element's back lobe (3GPP 38.901:
// up to 30 dB down), is reported at its mirror image. The roof carries arrays facing opposite
// ways, so such a path is also received, much stronger and through the front lobe, by the
// opposite array. A detected path of array a is declared a back-lobe image when the opposite
// array b has a detected path
//   - with (almost) the same AoD at the BS (the arrays are a few metres apart) and a delay
//     differing by at most the baseline between the arrays over v_c,
//   - whose vehicle-frame arrival direction agrees with a's mirrored direction better than with
//     a's reported one, within a tolerance for the parallax between the arrays,
//   - and whose gain is at least min_gain_ratio_db higher;
// its AoA is then mirrored (az -> pi - az) and flagged. Estimates and the known mounting yaws
// only: no truth.
namespace canyon::tracker {

struct BackLobeOptions {
  bool enabled = true;
  /// The opposite array's counterpart must be at least this much stronger, dB, >= 0.
  double min_gain_ratio_db = 3.0;
  /// Largest AoD difference (great-circle) between the two arrays' paths, rad, (0, pi/2]: the
  /// front and back arrays are 5 m apart, 14 deg of parallax seen from 20 m.
  double aod_tolerance_rad = degToRad(15.0);
  /// Largest difference of the vehicle-frame arrival azimuths (parallax again), rad, (0, pi/2].
  double direction_tolerance_rad = degToRad(30.0);
  /// Slack on the delay difference, which cannot exceed the arrays' baseline / v_c, s, >= 0.
  double delay_slack_s = 1e-9;

  bool IsValid(std::string* why) const;
};

/// Mirrors the back-lobe images among the detected paths of every array (PathEstimate::aoa_local,
/// the Z row's AoA az and PathEstimate::back_lobe). Returns how many it mirrored.
int resolveBackLobes(const radio::EgoArrayLayout& layout, const BackLobeOptions& options,
                     std::array<ArrayChannelEstimate, radio::kNumEgoArrays>* estimates);

/// Index of the array facing the opposite way of `array` (front <-> back, right <-> left), -1
/// when there is none (boresights not within 10 deg of opposite).
int oppositeArray(const radio::EgoArrayLayout& layout, int array);

}  // namespace canyon::tracker
