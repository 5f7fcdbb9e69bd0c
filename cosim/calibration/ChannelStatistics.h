#pragma once

#include <vector>

#include "channel/Path.h"

// Statistics of one array's channel at one snapshot, computed the same way for the authors'
// exported paths and for ours (docs/ray_tracer.md, "Comparison with the authors' channels").
// Over the K strongest paths (K = 12, the authors' export), p_i = |gain_i|^2, w_i = p_i / sum p:
//   within_10db, within_20db  #{i : 10 log10(p_i / p_max) >= -10 (-20)}, the strongest included
//   second_rel_db             10 log10(p_(2) / p_(1)), NaN with fewer than 2 paths
//   rms_delay_spread_s        sqrt(sum w_i (tau_i - tau_bar)^2), tau_bar = sum w_i tau_i
//   aoa_az_spread_rad         circular RMS of the AoA azimuth: mu = arg(sum w_i exp(j az_i)),
//                             d_i = wrap(az_i - mu) in (-pi, pi],
//                             sqrt(sum w_i d_i^2 - (sum w_i d_i)^2)
//   has_los, los_strongest    a LOS path (order 0) is among the K strongest / is the strongest
namespace canyon::cosim {

/// The authors' export keeps the 12 strongest paths per array.
inline constexpr int kComparedPathsPerArray = 12;

struct ChannelStatistics {
  int num_paths = 0;  ///< paths used (min(K, paths given)); 0: the other fields are undefined
  int within_10db = 0;
  int within_20db = 0;
  double second_rel_db = 0.0;
  double rms_delay_spread_s = 0.0;
  double aoa_az_spread_rad = 0.0;
  bool has_los = false;
  bool los_strongest = false;
};

/// Statistics of the `max_paths` strongest of `paths` (any order; zero-power paths ignored).
/// Throws std::invalid_argument if max_paths < 1.
ChannelStatistics channelStatistics(const std::vector<channel::Path>& paths,
                                    int max_paths = kComparedPathsPerArray);

/// Medians over a set of array-snapshots (those with num_paths > 0; second_rel_db over those
/// with at least 2 paths). `samples` counts the array-snapshots used; los_share and
/// los_strongest_share are shares of all array-snapshots given (an array without paths has no
/// LOS).
struct ChannelStatisticsMedians {
  int samples = 0;
  double los_share = 0.0;
  double los_strongest_share = 0.0;
  double within_10db = 0.0;
  double within_20db = 0.0;
  double second_rel_db = 0.0;
  double rms_delay_spread_s = 0.0;
  double aoa_az_spread_rad = 0.0;
};

/// Throws std::invalid_argument if no sample has a path.
ChannelStatisticsMedians medianStatistics(const std::vector<ChannelStatistics>& samples);

}  // namespace canyon::cosim
