#pragma once

#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "channel/bounds/CrlbTypes.h"

// summary.json's crlb and efficiency blocks (metrics.crlb, docs/crlb.md): the percentiles of the
// per-step bounds and, per estimator, its error p50 over the bound's p50.
namespace canyon::cosim {

class CrlbMetrics {
 public:
  /// One step's bound and the time it took, ms.
  void add(const bounds::StepBound& bound, double ms);

  /// summary["crlb"]: position_m, heading_deg, clock_ns, position_known_heading_m (steps with
  /// a finite pose bound), delay_ns and the four angles (deg) of each array's reference path
  /// (its LOS path when it has one, else its path with the most energy), step counts; and
  /// summary["efficiency"]: for every estimator of summary["position_error_m"] its p50 over the
  /// bound's (position, position_known_heading), for every one of
  /// summary["orientation_error_deg"] but the road direction its p50 over the heading bound's.
  /// Call after the error blocks are in `summary`.
  void addTo(nlohmann::ordered_json* summary) const;

  double msPerStep() const { return steps_ > 0 ? ms_ / steps_ : 0.0; }

 private:
  std::vector<double> position_m_, heading_deg_, clock_ns_, known_heading_m_;
  std::vector<double> delay_ns_, aoa_az_deg_, aoa_el_deg_, aod_az_deg_, aod_el_deg_;
  int steps_ = 0, unbounded_steps_ = 0, los_reference_paths_ = 0;
  double ms_ = 0.0;
};

}  // namespace canyon::cosim
