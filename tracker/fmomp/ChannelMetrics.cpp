#include "tracker/fmomp/ChannelMetrics.h"
#include "tracker/common/Statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace canyon::tracker {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

Percentiles percentiles(const std::vector<double>& values) {
  Percentiles p;
  p.count = static_cast<int>(values.size());
  p.p50 = percentile(values, 50.0);
  p.p80 = percentile(values, 80.0);
  p.p95 = percentile(values, 95.0);
  return p;
}

AngleErrorPercentiles anglePercentiles(const std::vector<const PathError*>& errors) {
  std::vector<double> aoa_az, aoa_el, aod_az, aod_el;
  for (const PathError* e : errors) {
    aoa_az.push_back(e->aoa_az_deg);
    aoa_el.push_back(e->aoa_el_deg);
    aod_az.push_back(e->aod_az_deg);
    aod_el.push_back(e->aod_el_deg);
  }
  return {percentiles(aoa_az), percentiles(aoa_el), percentiles(aod_az), percentiles(aod_el)};
}

PathError errorOf(const Eigen::Ref<const Eigen::Matrix<double, 1, kZColumns>>& z,
                  const TruePath& t) {
  PathError e;
  e.delay_ns = std::abs(z(kZDelay) - t.delay_rx_s) * 1e9;
  e.aoa_az_deg = radToDeg(std::abs(radio::wrapToPi(z(kZAoaAz) - t.aoa_local.az_rad)));
  e.aoa_el_deg = radToDeg(std::abs(z(kZAoaEl) - t.aoa_local.el_rad));
  e.aod_az_deg = radToDeg(std::abs(radio::wrapToPi(z(kZAodAz) - t.aod_local.az_rad)));
  e.aod_el_deg = radToDeg(std::abs(z(kZAodEl) - t.aod_local.el_rad));
  e.gain_db = z(kZGainAbs) > 0.0 ? 20.0 * std::log10(z(kZGainAbs))
                                 : -std::numeric_limits<double>::infinity();
  return e;
}

}  // namespace

bool ChannelMetricsOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(delay_scale_s) && delay_scale_s > 0.0))
    return fail(why, "ChannelMetricsOptions::delay_scale_s must be finite and > 0 (s)");
  if (!(std::isfinite(angle_scale_rad) && angle_scale_rad > 0.0))
    return fail(why, "ChannelMetricsOptions::angle_scale_rad must be finite and > 0 (rad)");
  for (std::size_t i = 0; i < gain_bin_edges_db.size(); ++i) {
    if (!std::isfinite(gain_bin_edges_db[i]) ||
        (i > 0 && !(gain_bin_edges_db[i] > gain_bin_edges_db[i - 1])))
      return fail(why,
                  "ChannelMetricsOptions::gain_bin_edges_db must be finite and increasing (dB)");
  }
  return true;
}

double matchDistance(const Eigen::Ref<const Eigen::Matrix<double, 1, kZColumns>>& z_row,
                     const TruePath& truth, const ChannelMetricsOptions& options) {
  const double dt = (z_row(kZDelay) - truth.delay_rx_s) / options.delay_scale_s;
  const double a = options.angle_scale_rad;
  const double d1 = radio::wrapToPi(z_row(kZAoaAz) - truth.aoa_local.az_rad) / a;
  const double d2 = (z_row(kZAoaEl) - truth.aoa_local.el_rad) / a;
  const double d3 = radio::wrapToPi(z_row(kZAodAz) - truth.aod_local.az_rad) / a;
  const double d4 = (z_row(kZAodEl) - truth.aod_local.el_rad) / a;
  return std::sqrt(dt * dt + d1 * d1 + d2 * d2 + d3 * d3 + d4 * d4);
}

std::vector<PathError> matchToTruth(const ZMatrix& z, int rows, const std::vector<TruePath>& truth,
                                    const ChannelMetricsOptions& options) {
  std::vector<PathError> out;
  if (truth.empty()) return out;
  rows = std::min<int>(rows, static_cast<int>(z.rows()));
  for (int i = 0; i < rows; ++i) {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < truth.size(); ++t) {
      const double d = matchDistance(z.row(i), truth[t], options);
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(t);
      }
    }
    PathError e = errorOf(z.row(i), truth[best]);
    e.distance = best_d;
    e.truth_index = best;
    out.push_back(e);
  }
  return out;
}

std::vector<PathError> matchToTruth(const ArrayChannelEstimate& estimate,
                                    const std::vector<TruePath>& truth,
                                    const ChannelMetricsOptions& options) {
  ZMatrix z(estimate.z.rows(), kZColumns);
  int rows = 0;
  for (Eigen::Index i = 0; i < estimate.z.rows(); ++i) {
    const bool keep = i < static_cast<Eigen::Index>(estimate.paths.size()) &&
                      (!options.detected_only || estimate.paths[i].detected);
    if (keep) z.row(rows++) = estimate.z.row(i);
  }
  return matchToTruth(z, rows, truth, options);
}

ChannelErrorAccumulator::ChannelErrorAccumulator(const ChannelMetricsOptions& options)
    : options_(options) {}

void ChannelErrorAccumulator::add(const std::vector<PathError>& errors) {
  errors_.insert(errors_.end(), errors.begin(), errors.end());
}

ChannelErrorSummary ChannelErrorAccumulator::summary() const {
  ChannelErrorSummary s;
  std::vector<double> delays;
  std::vector<const PathError*> all;
  const std::size_t num_bins = options_.gain_bin_edges_db.size() + 1;
  std::vector<std::vector<const PathError*>> bins(num_bins);
  for (const PathError& e : errors_) {
    delays.push_back(e.delay_ns);
    all.push_back(&e);
    std::size_t b = 0;
    while (b < options_.gain_bin_edges_db.size() && e.gain_db >= options_.gain_bin_edges_db[b]) ++b;
    bins[b].push_back(&e);
  }
  s.delay_ns = percentiles(delays);
  s.angles = anglePercentiles(all);
  for (const std::vector<const PathError*>& bin : bins)
    s.angles_by_gain.push_back(anglePercentiles(bin));
  s.gain_bin_edges_db = options_.gain_bin_edges_db;
  return s;
}

}  // namespace canyon::tracker
