#include "cosim/loop/CrlbMetrics.h"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "channel/radio/Constants.h"
#include "cosim/records/SummaryFile.h"

namespace canyon::cosim {
namespace {

void addFinite(std::vector<double>* v, double x) {
  if (std::isfinite(x)) v->push_back(x);
}

/// p50 of summary[block][estimator], NaN when absent.
double p50(const nlohmann::ordered_json& block, const std::string& key) {
  if (!block.is_object() || !block.contains(key)) return std::nan("");
  const nlohmann::ordered_json& e = block.at(key);
  if (!e.is_object() || !e.contains("p50") || !e.at("p50").is_number()) return std::nan("");
  return e.at("p50").get<double>();
}

}  // namespace

void CrlbMetrics::add(const bounds::StepBound& bound, double ms) {
  ++steps_;
  ms_ += ms;
  if (!bound.computed) return;
  const bounds::PoseBound& p = bound.pose;
  if (p.valid && std::isfinite(p.position_m)) {
    position_m_.push_back(p.position_m);
    addFinite(&heading_deg_, radToDeg(p.heading_rad));
    addFinite(&clock_ns_, p.clock_s * 1e9);
    addFinite(&known_heading_m_, p.position_known_heading_m);
  } else {
    ++unbounded_steps_;
  }
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const bounds::PathBound& r = bound.reference_path[static_cast<std::size_t>(a)];
    if (!r.valid) continue;
    los_reference_paths_ += bound.reference_path_los[static_cast<std::size_t>(a)] ? 1 : 0;
    addFinite(&delay_ns_, r.delay_s * 1e9);
    addFinite(&aoa_az_deg_, radToDeg(r.aoa_az_rad));
    addFinite(&aoa_el_deg_, radToDeg(r.aoa_el_rad));
    addFinite(&aod_az_deg_, radToDeg(r.aod_az_rad));
    addFinite(&aod_el_deg_, radToDeg(r.aod_el_rad));
  }
}

void CrlbMetrics::addTo(nlohmann::ordered_json* summary) const {
  nlohmann::ordered_json& c = (*summary)["crlb"];
  c["position_m"] = percentileSummary(position_m_);
  c["heading_deg"] = percentileSummary(heading_deg_);
  c["clock_ns"] = percentileSummary(clock_ns_);
  c["position_known_heading_m"] = percentileSummary(known_heading_m_);
  c["delay_ns"] = percentileSummary(delay_ns_);
  c["aoa_az_deg"] = percentileSummary(aoa_az_deg_);
  c["aoa_el_deg"] = percentileSummary(aoa_el_deg_);
  c["aod_az_deg"] = percentileSummary(aod_az_deg_);
  c["aod_el_deg"] = percentileSummary(aod_el_deg_);
  c["bounded_steps"] = static_cast<int>(position_m_.size());
  c["unbounded_steps"] = unbounded_steps_;
  c["reference_paths"] = static_cast<int>(delay_ns_.size());
  c["los_reference_paths"] = los_reference_paths_;

  // Efficiency: an estimator's error p50 over the bound's p50 (>= 1 for an unbiased
  // single-step estimator; filters with memory may go below).
  const double bound_position = p50(c, "position_m");
  const double bound_known = p50(c, "position_known_heading_m");
  const double bound_heading = p50(c, "heading_deg");
  nlohmann::ordered_json efficiency = nlohmann::ordered_json::object();
  if (summary->contains("position_error_m") && (*summary)["position_error_m"].is_object()) {
    const nlohmann::ordered_json& block = (*summary)["position_error_m"];
    for (auto it = block.begin(); it != block.end(); ++it) {
      const std::string& name = it.key();
      const double e = p50(block, name);
      if (!std::isfinite(e)) continue;
      if (bound_position > 0.0) efficiency[name]["position"] = e / bound_position;
      if (bound_known > 0.0) efficiency[name]["position_known_heading"] = e / bound_known;
    }
  }
  if (summary->contains("orientation_error_deg") &&
      (*summary)["orientation_error_deg"].is_object()) {
    const nlohmann::ordered_json& block = (*summary)["orientation_error_deg"];
    for (auto it = block.begin(); it != block.end(); ++it) {
      const std::string& name = it.key();
      if (name == "road_direction") continue;  // a map fact, not an estimator
      const double e = p50(block, name);
      if (std::isfinite(e) && bound_heading > 0.0) efficiency[name]["heading"] = e / bound_heading;
    }
  }
  (*summary)["efficiency"] = efficiency;
}

}  // namespace canyon::cosim
