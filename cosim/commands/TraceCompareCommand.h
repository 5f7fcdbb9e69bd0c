#pragma once

#include <array>
#include <string>
#include <vector>

#include "channel/radio/ArrayLayout.h"
#include "cosim/calibration/ChannelStatistics.h"
#include "cosim/config/CosimConfig.h"

// `cosim trace --compare DIR`: our ray tracer at the ego poses of an export in the authors'
// format (data/authors_raytrace/README.md), every Nth snapshot, the 12 strongest paths of each
// of the 4 arrays, against the export's own paths: the medians over array-snapshots of the
// statistics of ChannelStatistics.h, side by side (docs/ray_tracer.md, "Comparison with the
// authors' channels"). The BS is put where the export has it (as `cosim import` does); the
// scene is the scenario's buildings, without other vehicles.
namespace canyon::cosim {

struct TraceCompareRequest {
  std::string dir;                   ///< the export's folder (AP_pos.txt, UE_pos.txt, ...)
  int every = 1;                     ///< use snapshots 0, every, 2 every, ...; >= 1
  double export_tx_power_dbm = 0.0;  ///< the export's transmit power (AuthorsRaytraceOptions)
  std::string out_dir;               ///< optional: comparison.csv, comparison.md, samples.csv
  bool overwrite = false;            ///< an earlier result at out_dir may be replaced
};

struct TraceComparison {
  int snapshots = 0;                       ///< snapshots compared
  ChannelStatisticsMedians ours, authors;  ///< pooled over the 4 arrays
  /// Per array (front, back, right, left: radio::EgoArrayLayout's order).
  std::array<ChannelStatisticsMedians, radio::kNumEgoArrays> ours_by_array, authors_by_array;
  /// Per array-snapshot, in order (snapshot, array): ours and the authors'.
  std::vector<int> snapshot_index, array_index;
  std::vector<ChannelStatistics> ours_samples, authors_samples;
};

/// Traces and compares. Throws ConfigError (bad request) or std::runtime_error (bad files).
TraceComparison compareWithAuthors(const CosimConfig& config, const TraceCompareRequest& request);

/// The side-by-side tables as markdown, pooled and per array (and as CSV:
/// statistic,ours,authors,ratio,snapshots,samples_ours,samples_authors,array with array "all"
/// for the pooled rows, then front, back, right, left).
std::string comparisonMarkdown(const TraceComparison& c);
std::string comparisonCsv(const TraceComparison& c);

/// compareWithAuthors, the markdown table on stdout, the files in out_dir (if given).
void runTraceCompare(const CosimConfig& config, const std::string& effective_ini,
                     const TraceCompareRequest& request);

}  // namespace canyon::cosim
