#pragma once

#include <string>
#include <vector>

#include "channel/radio/Constants.h"
#include "channel/radio/Ura.h"
#include "tracker/fmomp/ChannelEstimate.h"

// Channel-estimation errors as in the paper's Sec. IV-A / Fig. (b)-(d): every estimated path is
// matched to its closest true path, and the percentiles (50, 80, 95) of the delay error (ns) and
// of the four angle errors (deg) are taken over all steps; the angle errors are also split by
// the estimated path gain |alpha| (Fig. (d)).
//
// The truth comes in as plain numbers the caller converts (so this library needs no truth
// types): the delay on the receiver's clock (true ToA + receiver clock error, i.e. what a
// perfect F-MOMP would report as Z's t) and the angles local to the arrays.
//
// Matching distance (dimensionless):
//   D = sqrt(((t_e - t_t) / delay_scale)^2 + sum_{4 angles} (wrap(x_e - x_t) / angle_scale)^2),
// by default 1 ns of delay weighs as 1 deg of angle. Many estimates may match the same true
// path (the paper's "closest counterparts").
namespace canyon::tracker {

struct TruePath {
  double delay_rx_s = 0.0;     ///< true ToA + receiver clock error, s
  radio::Direction aoa_local;  ///< at the ego array, local
  radio::Direction aod_local;  ///< at the BS, local
  double gain_abs = 0.0;       ///< |alpha|, linear (not used for matching)
};

struct ChannelMetricsOptions {
  double delay_scale_s = 1e-9;             ///< delay error worth one unit of D, s, > 0
  double angle_scale_rad = degToRad(1.0);  ///< angle error worth one unit of D, rad, > 0
  /// Edges of the |alpha| bins (20 log10 |alpha|, dB, increasing) of the split by path gain:
  /// bins (-inf, e_0), [e_0, e_1), ..., [e_last, inf).
  std::vector<double> gain_bin_edges_db = {-120.0, -110.0, -100.0};
  bool detected_only = true;  ///< match only detected paths (ArrayChannelEstimate input)

  bool IsValid(std::string* why) const;
};

/// Absolute errors of one estimated path against its matched true path.
struct PathError {
  double delay_ns = 0.0;
  double aoa_az_deg = 0.0;
  double aoa_el_deg = 0.0;
  double aod_az_deg = 0.0;
  double aod_el_deg = 0.0;
  double gain_db = 0.0;   ///< estimated 20 log10 |alpha|
  double distance = 0.0;  ///< D
  int truth_index = -1;
};

/// D between an estimated path (a row of Z) and a true path.
double matchDistance(const Eigen::Ref<const Eigen::Matrix<double, 1, kZColumns>>& z_row,
                     const TruePath& truth, const ChannelMetricsOptions& options);

/// Each of the first `rows` rows of Z matched to its closest true path (empty when there is no
/// true path).
std::vector<PathError> matchToTruth(const ZMatrix& z, int rows, const std::vector<TruePath>& truth,
                                    const ChannelMetricsOptions& options = {});
/// The paths of an estimate (detected ones when options.detected_only).
std::vector<PathError> matchToTruth(const ArrayChannelEstimate& estimate,
                                    const std::vector<TruePath>& truth,
                                    const ChannelMetricsOptions& options = {});

struct Percentiles {
  double p50 = 0.0;
  double p80 = 0.0;
  double p95 = 0.0;
  int count = 0;
};

struct AngleErrorPercentiles {
  Percentiles aoa_az_deg;
  Percentiles aoa_el_deg;
  Percentiles aod_az_deg;
  Percentiles aod_el_deg;
};

struct ChannelErrorSummary {
  Percentiles delay_ns;
  AngleErrorPercentiles angles;
  /// Per |alpha| bin of ChannelMetricsOptions::gain_bin_edges_db (edges.size() + 1 bins).
  std::vector<AngleErrorPercentiles> angles_by_gain;
  std::vector<double> gain_bin_edges_db;
};

/// Collects matched errors over steps (and arrays) and summarises them.
class ChannelErrorAccumulator {
 public:
  explicit ChannelErrorAccumulator(const ChannelMetricsOptions& options = {});
  void add(const std::vector<PathError>& errors);
  int size() const { return static_cast<int>(errors_.size()); }
  ChannelErrorSummary summary() const;

 private:
  ChannelMetricsOptions options_;
  std::vector<PathError> errors_;
};

}  // namespace canyon::tracker
