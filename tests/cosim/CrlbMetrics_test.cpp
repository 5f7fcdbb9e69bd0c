#include "cosim/loop/CrlbMetrics.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "channel/radio/Constants.h"

namespace canyon::cosim {
namespace {

bounds::StepBound stepBound(double position_m, double heading_rad) {
  bounds::StepBound b;
  b.computed = true;
  b.pose.valid = true;
  b.pose.position_m = position_m;
  b.pose.position_known_heading_m = 0.5 * position_m;
  b.pose.heading_rad = heading_rad;
  b.pose.clock_s = 1e-13;
  b.reference_path[0].valid = true;
  b.reference_path[0].delay_s = 2e-15;
  b.reference_path[0].aoa_az_rad = degToRad(1e-4);
  b.reference_path[0].aoa_el_rad = degToRad(2e-4);
  b.reference_path[0].aod_az_rad = degToRad(3e-4);
  b.reference_path[0].aod_el_rad = degToRad(4e-4);
  b.reference_path_los[0] = true;
  return b;
}

// Efficiency is table-driven: every estimator of position_error_m (a "fused" one included) and
// of orientation_error_deg but the road direction, its p50 over the bound's p50.
TEST(CrlbMetrics, EfficiencyOfEveryEstimatorInTheSummary) {
  CrlbMetrics m;
  m.add(stepBound(1e-5, degToRad(1e-5)), 2.0);
  m.add(stepBound(3e-5, degToRad(3e-5)), 4.0);
  m.add(stepBound(2e-5, degToRad(2e-5)), 3.0);
  bounds::StepBound singular;
  singular.computed = true;
  m.add(singular, 1.0);
  nlohmann::ordered_json summary;
  summary["position_error_m"]["wls"]["p50"] = 0.2;
  summary["position_error_m"]["fused"]["p50"] = 0.02;
  summary["orientation_error_deg"]["vochat"]["p50"] = 0.1;
  summary["orientation_error_deg"]["road_direction"]["p50"] = 0.7;
  m.addTo(&summary);
  const nlohmann::ordered_json& c = summary["crlb"];
  EXPECT_NEAR(c["position_m"]["p50"].get<double>(), 2e-5, 1e-18);
  EXPECT_NEAR(c["heading_deg"]["p50"].get<double>(), 2e-5, 1e-15);
  EXPECT_NEAR(c["delay_ns"]["p50"].get<double>(), 2e-6, 1e-18);
  EXPECT_NEAR(c["aod_el_deg"]["p50"].get<double>(), 4e-4, 1e-15);
  EXPECT_EQ(c["bounded_steps"].get<int>(), 3);
  EXPECT_EQ(c["unbounded_steps"].get<int>(), 1);
  const nlohmann::ordered_json& e = summary["efficiency"];
  EXPECT_NEAR(e["wls"]["position"].get<double>(), 0.2 / 2e-5, 1e-6);
  EXPECT_NEAR(e["wls"]["position_known_heading"].get<double>(), 0.2 / 1e-5, 1e-6);
  EXPECT_NEAR(e["fused"]["position"].get<double>(), 0.02 / 2e-5, 1e-6);
  EXPECT_NEAR(e["vochat"]["heading"].get<double>(), 0.1 / 2e-5, 1e-6);
  EXPECT_FALSE(e.contains("road_direction"));
  EXPECT_NEAR(m.msPerStep(), 2.5, 1e-12);
}

}  // namespace
}  // namespace canyon::cosim
