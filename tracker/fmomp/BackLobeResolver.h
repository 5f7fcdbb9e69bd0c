#pragma once

#include <array>
#include <string>

#include "channel/radio/ArrayLayout.h"
#include "channel/radio/Constants.h"
#include "tracker/fmomp/ChannelEstimate.h"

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
//   - and whose gain is higher by about what the element pattern predicts for the two
//     directions (a front path mistaken for an image would be far less attenuated at a);
// its AoA is then mirrored (az -> pi - az) and flagged. Estimates and the known mounting yaws
// only: no truth.
namespace canyon::tracker {

struct BackLobeOptions {
  bool enabled = true;
  // The ego elements' horizontal pattern (3GPP TR 38.901 Table 7.3-1, a known hardware fact):
  // A(az) = min(12 (az / beamwidth)^2, max_attenuation) dB below boresight.
  double element_beamwidth_rad = degToRad(65.0);  ///< 3 dB beamwidth, rad, (0, pi]
  double element_max_attenuation_db = 30.0;       ///< front-back ratio, dB, > 0
  /// The opposite array's counterpart must be stronger by at least the pattern's prediction
  /// A(pi - |az_a|) - A(|az_b|) minus this, dB, >= 0 (a path that really is in front of a is
  /// not attenuated that much more at a than at b).
  double gain_ratio_tolerance_db = 5.0;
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
