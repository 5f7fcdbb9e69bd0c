#include "cosim/loop/ChannelErrors.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include <nlohmann/json.hpp>

#include "channel/radio/Ura.h"
#include "tracker/common/Statistics.h"
#include "tracker/fmomp/ChannelMetrics.h"

namespace canyon::cosim {
namespace {

/// p50/p80/p95 of `v`; null for no values.
nlohmann::ordered_json percentiles(std::vector<double> v) {
  nlohmann::ordered_json j;
  if (v.empty()) return j;
  std::sort(v.begin(), v.end());
  j["p50"] = tracker::percentileOfSorted(v, 50);
  j["p80"] = tracker::percentileOfSorted(v, 80);
  j["p95"] = tracker::percentileOfSorted(v, 95);
  return j;
}

}  // namespace

void ChannelErrors::add(const tracker::ArrayChannelEstimate& estimate, int array,
                        const std::vector<channel::Path>& truth, double heading_rad,
                        double clock_error_s) {
  if (truth.empty()) return;
  // Truth as the tracker's metrics take it: delay on the receiver clock, local angles.
  std::vector<tracker::TruePath> local;
  local.reserve(truth.size());
  for (const channel::Path& t : truth) {
    tracker::TruePath p;
    p.delay_rx_s = t.delay_s + clock_error_s;
    p.aoa_local = radio::egoLocalFromGlobal(layout_, array, heading_rad,
                                            radio::Direction{t.aoa_az_rad, t.aoa_el_rad});
    p.aod_local = radio::bsLocalFromGlobal(bs_, radio::Direction{t.aod_az_rad, t.aod_el_rad});
    p.gain_abs = std::abs(t.gain);
    local.push_back(p);
  }
  for (const tracker::PathError& e : tracker::matchToTruth(estimate, local)) {
    if (e.truth_index < 0) continue;
    errors_.push_back(Error{e.delay_ns, e.aoa_az_deg, e.aoa_el_deg, e.aod_az_deg, e.aod_el_deg,
                            std::norm(truth[e.truth_index].gain)});
  }
}

nlohmann::ordered_json ChannelErrors::summary() const {
  nlohmann::ordered_json j;
  if (errors_.empty()) return j;
  auto column = [](const std::vector<Error>& es, double Error::*field) {
    std::vector<double> v;
    for (const Error& e : es) v.push_back(e.*field);
    return v;
  };
  auto fill = [&](nlohmann::ordered_json* out, const std::vector<Error>& es) {
    (*out)["delay_ns"] = percentiles(column(es, &Error::delay_ns));
    (*out)["aoa_az_deg"] = percentiles(column(es, &Error::aoa_az_deg));
    (*out)["aoa_el_deg"] = percentiles(column(es, &Error::aoa_el_deg));
    (*out)["aod_az_deg"] = percentiles(column(es, &Error::aod_az_deg));
    (*out)["aod_el_deg"] = percentiles(column(es, &Error::aod_el_deg));
  };
  fill(&j, errors_);
  j["matched_paths"] = static_cast<int>(errors_.size());
  // Split by the matched true path's power, as the paper's Fig. (d).
  std::vector<double> powers = column(errors_, &Error::power);
  std::sort(powers.begin(), powers.end());
  const double median = tracker::percentileOfSorted(powers, 50);
  std::vector<Error> strong, weak;
  for (const Error& e : errors_) (e.power >= median ? strong : weak).push_back(e);
  fill(&j["strong_paths"], strong);
  fill(&j["weak_paths"], weak);
  return j;
}

}  // namespace canyon::cosim
