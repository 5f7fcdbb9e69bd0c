#include "cosim/loop/MisspecifiedSummary.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "channel/radio/Constants.h"

namespace canyon::cosim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double at(const nlohmann::ordered_json& j, const char* key) {
  return j.at(key).get<double>();
}

// Four bounded steps and one unbounded; estimator errors NaN where the estimator gave no fix
// (ekf never, fused on two steps). Every figure below is worked out by hand.
MisspecifiedSummary handMadeSummary(const MisspecifiedMetricsOptions& o) {
  MisspecifiedSummary s(o);
  //                 lb  mcrb crlb  bias model grid noise  wls  ekf   ukf  vpchat fused
  s.addBudget({1.0,
               0.1,
               0.01,
               0.9,
               3.0,
               1.0,
               0.0,
               {0.5, kNaN, 2.0, kNaN, 1.5},
               {2.0, kNaN, 1.0, kNaN, 1.0}});
  s.addBudget({2.0,
               0.2,
               0.02,
               1.9,
               0.0,
               1.0,
               0.0,
               {3.0, kNaN, 2.0, kNaN, kNaN},
               {2.0, kNaN, 1.0, kNaN, kNaN}});
  s.addBudget({3.0,
               0.3,
               kNaN,
               2.9,
               0.0,
               1.0,
               0.0,
               {4.0, kNaN, 2.0, kNaN, 4.0},
               {2.0, kNaN, 1.0, kNaN, 3.0}});
  s.addBudget({4.0,
               0.4,
               0.04,
               3.9,
               4.0,
               1.0,
               0.0,
               {5.0, kNaN, 2.0, kNaN, kNaN},
               {2.0, kNaN, 1.0, kNaN, kNaN}});
  for (int i = 0; i < 4; ++i) s.addComputedStep(10.0, true);
  s.addComputedStep(30.0, false);
  //  lb   mcrb  model grid noise measured | lb  model grid noise measured (AoA)
  s.addChannelBudget({0.1, 0.01, 0.3, 3.0, 0.0, 3.0, 1.0, 0.0, 0.0, 1.0, 1.0});
  s.addChannelBudget({0.3, 0.03, 0.4, 4.0, 0.0, 4.0, 2.0, 0.0, 0.0, 7.0, 7.0});
  GospaResult g;
  g.distance = 1.0, g.num_missed = 0, g.num_false = 2, g.assigned = 1, g.localisation = 4.0;
  s.addGospa(g);
  g.distance = 2.0, g.num_missed = 1, g.num_false = 0, g.assigned = 0, g.localisation = 0.0;
  s.addGospa(g);
  g.distance = 3.0, g.num_missed = 2, g.num_false = 0, g.assigned = 2, g.localisation = 2.0;
  s.addGospa(g);
  s.addAssignedPair(0.1, 1.0, 2.0);
  s.addAssignedPair(0.3, 3.0, 4.0);
  return s;
}

TEST(MisspecifiedSummary, PercentilesSharesAndCountsOfTheBound) {
  MisspecifiedMetricsOptions o;
  o.every_steps = 7;
  o.budget_gate = 1.5;
  nlohmann::ordered_json j;
  handMadeSummary(o).addTo(&j);
  const nlohmann::ordered_json& m = j.at("mcrb");
  EXPECT_EQ(m.at("every_steps").get<int>(), 7);
  EXPECT_DOUBLE_EQ(at(m, "budget_gate_cells"), 1.5);
  EXPECT_EQ(m.at("computed_steps").get<int>(), 5);
  EXPECT_EQ(m.at("bounded_steps").get<int>(), 4);
  EXPECT_EQ(m.at("unbounded_steps").get<int>(), 1);
  EXPECT_DOUBLE_EQ(at(m, "ms_per_computed_step"), 14.0);  // (4 x 10 + 30) / 5
  // Linear interpolation between order statistics: rank p / 100 * (n - 1).
  const nlohmann::ordered_json& lb = m.at("position_lb_m");
  EXPECT_DOUBLE_EQ(at(lb, "p50"), 2.5);
  EXPECT_NEAR(at(lb, "p80"), 3.4, 1e-12);   // rank 2.4
  EXPECT_NEAR(at(lb, "p95"), 3.85, 1e-12);  // rank 2.85
  EXPECT_DOUBLE_EQ(at(lb, "mean"), 2.5);
  EXPECT_NEAR(at(m.at("position_mcrb_m"), "p50"), 0.25, 1e-15);
  EXPECT_NEAR(at(m.at("position_model_limit_m"), "p50"), 2.4, 1e-15);
  // The CRLB's NaN step is left out: p50 of {0.01, 0.02, 0.04}.
  EXPECT_NEAR(at(m.at("position_crlb_m"), "p50"), 0.02, 1e-15);
  EXPECT_NEAR(at(m.at("reference_path_delay_lb_ns"), "p50"), 0.2, 1e-15);
  EXPECT_NEAR(at(m.at("reference_path_aoa_az_lb_deg"), "p50"), 1.5, 1e-15);
  // Below the LB, strictly: wls 0.5 < 1 only; ukf 2 < 3 and 2 < 4 (2 = 2 is not below);
  // fused on its two steps 1.5 > 1, 4 > 3; ekf has no fix and no entry.
  const nlohmann::ordered_json& below = m.at("share_of_steps_below_lb");
  EXPECT_DOUBLE_EQ(at(below, "wls"), 0.25);
  EXPECT_DOUBLE_EQ(at(below, "ukf"), 0.5);
  EXPECT_DOUBLE_EQ(at(below, "fused"), 0.0);
  EXPECT_FALSE(below.contains("ekf"));
  EXPECT_FALSE(below.contains("vpchat"));
  const nlohmann::ordered_json& ratio = m.at("error_p50_over_lb_p50");
  EXPECT_NEAR(at(ratio, "wls"), 3.5 / 2.5, 1e-15);
  EXPECT_NEAR(at(ratio, "ukf"), 2.0 / 2.5, 1e-15);
  EXPECT_NEAR(at(ratio, "fused"), 2.75 / 2.5, 1e-15);
}

TEST(MisspecifiedSummary, ErrorBudgetRmsOverTheStepsOfEachEstimator) {
  nlohmann::ordered_json j;
  handMadeSummary({}).addTo(&j);
  const nlohmann::ordered_json& pos = j.at("error_budget").at("position_m");
  const nlohmann::ordered_json& wls = pos.at("wls");
  EXPECT_EQ(wls.at("steps").get<int>(), 4);
  EXPECT_NEAR(at(wls, "measured_rms"), std::sqrt((0.25 + 9 + 16 + 25) / 4), 1e-12);
  EXPECT_NEAR(at(wls, "model_limit_rms"), 2.5, 1e-12);  // sqrt((9 + 16) / 4)
  EXPECT_NEAR(at(wls, "grid_greedy_rms"), 1.0, 1e-12);
  EXPECT_NEAR(at(wls, "noise_rms"), 0.0, 1e-12);
  EXPECT_NEAR(at(wls, "localisation_rms"), 2.0, 1e-12);
  EXPECT_NEAR(at(wls, "quadrature_sum"), std::sqrt(11.25), 1e-12);
  EXPECT_NEAR(at(wls, "quadrature_sum_over_measured"), std::sqrt(11.25 / 12.5625), 1e-12);
  // The fused pose's parts only over its two steps (model 3 and 0).
  const nlohmann::ordered_json& fused = pos.at("fused");
  EXPECT_EQ(fused.at("steps").get<int>(), 2);
  EXPECT_NEAR(at(fused, "measured_rms"), std::sqrt((2.25 + 16) / 2), 1e-12);
  EXPECT_NEAR(at(fused, "model_limit_rms"), std::sqrt(4.5), 1e-12);
  EXPECT_NEAR(at(fused, "localisation_rms"), std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(at(fused, "quadrature_sum_over_measured"), std::sqrt(10.5 / 9.125), 1e-12);
  EXPECT_FALSE(pos.contains("ekf"));
  const nlohmann::ordered_json& all = pos.at("all_steps");
  EXPECT_NEAR(at(all, "model_limit_rms"), 2.5, 1e-12);
  EXPECT_NEAR(at(all, "mcrb_rms"), std::sqrt(0.075), 1e-12);  // sqrt((.01+.04+.09+.16)/4)

  const nlohmann::ordered_json& d = j.at("error_budget").at("reference_path_delay_ns");
  EXPECT_EQ(d.at("reference_paths").get<int>(), 2);
  EXPECT_NEAR(at(d, "measured_rms"), std::sqrt(12.5), 1e-12);
  EXPECT_NEAR(at(d, "model_limit_rms"), std::sqrt(0.125), 1e-12);
  EXPECT_NEAR(at(d, "grid_greedy_rms"), std::sqrt(12.5), 1e-12);
  EXPECT_NEAR(at(d, "quadrature_sum_over_measured"), std::sqrt(12.625 / 12.5), 1e-12);
  EXPECT_NEAR(at(d, "mcrb_rms"), std::sqrt(0.0005), 1e-12);
  const nlohmann::ordered_json& a = j.at("error_budget").at("reference_path_aoa_az_deg");
  EXPECT_NEAR(at(a, "noise_rms"), 5.0, 1e-12);  // sqrt((1 + 49) / 2)
  EXPECT_NEAR(at(a, "quadrature_sum_over_measured"), 1.0, 1e-12);
}

TEST(MisspecifiedSummary, GospaPercentilesAndItsStatedScales) {
  nlohmann::ordered_json j;
  handMadeSummary({}).addTo(&j);
  const nlohmann::ordered_json& g = j.at("channel_gospa");
  EXPECT_EQ(g.at("array_steps").get<int>(), 3);
  EXPECT_DOUBLE_EQ(at(g, "cutoff"), 2.0);
  EXPECT_NEAR(at(g, "delay_scale_ns"), 1.0, 1e-12);
  EXPECT_NEAR(at(g, "aoa_scale_deg"), radToDeg(2.0 / 12.0), 1e-12);
  EXPECT_DOUBLE_EQ(at(g.at("gospa"), "p50"), 2.0);
  EXPECT_DOUBLE_EQ(at(g.at("missed_strong_paths"), "p50"), 1.0);
  EXPECT_NEAR(at(g.at("false_paths"), "mean"), 2.0 / 3.0, 1e-15);
  // sqrt(localisation / assigned) of the results with pairs: 2 and 1.
  EXPECT_DOUBLE_EQ(at(g.at("assigned_rms_distance"), "p50"), 1.5);
  EXPECT_NEAR(at(g.at("assigned_delay_error_ns"), "p50"), 0.2, 1e-15);
  EXPECT_NEAR(at(g.at("assigned_aod_az_error_deg"), "p95"), 3.9, 1e-12);
}

TEST(MisspecifiedSummary, InvalidOptionsNameTheField) {
  MisspecifiedMetricsOptions o;
  o.every_steps = 0;
  try {
    MisspecifiedSummary s(o);
    FAIL() << "every_steps = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("every_steps"), std::string::npos) << e.what();
  }
  o = {};
  o.gospa.cutoff = -1.0;
  EXPECT_THROW(MisspecifiedSummary{o}, std::invalid_argument);
}

}  // namespace
}  // namespace canyon::cosim
