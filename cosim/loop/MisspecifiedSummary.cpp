#include "cosim/loop/MisspecifiedSummary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "channel/radio/Constants.h"
#include "cosim/records/SummaryFile.h"
#include "tracker/common/Statistics.h"

namespace canyon::cosim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double rms(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace

bool MisspecifiedMetricsOptions::IsValid(std::string* why) const {
  if (every_steps < 1) {
    if (why) *why = "every_steps must be >= 1";
    return false;
  }
  if (!(budget_gate > 0.0)) {
    if (why) *why = "budget_gate must be > 0";
    return false;
  }
  if (!(strong_path_range_db > 0.0)) {
    if (why) *why = "strong_path_range_db must be > 0";
    return false;
  }
  std::string inner;
  if (!gospa.IsValid(&inner)) {
    if (why) *why = "gospa." + inner;
    return false;
  }
  return true;
}

MisspecifiedSummary::MisspecifiedSummary(const MisspecifiedMetricsOptions& options)
    : options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("MisspecifiedMetricsOptions: " + why);
}

void MisspecifiedSummary::addComputedStep(double ms, bool bounded) {
  ++computed_;
  invalid_ += bounded ? 0 : 1;
  computed_ms_ += ms;
}

void MisspecifiedSummary::addGospa(const GospaResult& g) {
  gospa_.push_back(g.distance);
  gospa_missed_.push_back(g.num_missed);
  gospa_false_.push_back(g.num_false);
  if (g.assigned > 0) gospa_localisation_rms_.push_back(std::sqrt(g.localisation / g.assigned));
}

void MisspecifiedSummary::addAssignedPair(double delay_ns, double aoa_az_deg, double aod_az_deg) {
  gospa_delay_ns_.push_back(delay_ns);
  gospa_aoa_az_deg_.push_back(aoa_az_deg);
  gospa_aod_az_deg_.push_back(aod_az_deg);
}

void MisspecifiedSummary::addTo(nlohmann::ordered_json* summary) const {
  using nlohmann::ordered_json;
  const auto column = [&](double MisspecifiedStepBudget::*f) {
    std::vector<double> v;
    for (const MisspecifiedStepBudget& b : budgets_)
      if (std::isfinite(b.*f)) v.push_back(b.*f);
    return v;
  };
  ordered_json& m = (*summary)["mcrb"];
  m["every_steps"] = options_.every_steps;
  m["budget_gate_cells"] = options_.budget_gate;
  m["computed_steps"] = computed_;
  m["bounded_steps"] = static_cast<int>(budgets_.size());
  m["unbounded_steps"] = invalid_;
  m["position_lb_m"] = percentileSummary(column(&MisspecifiedStepBudget::lb_m));
  m["position_mcrb_m"] = percentileSummary(column(&MisspecifiedStepBudget::mcrb_m));
  m["position_model_limit_m"] = percentileSummary(column(&MisspecifiedStepBudget::bias_m));
  m["position_crlb_m"] = percentileSummary(column(&MisspecifiedStepBudget::crlb_m));
  std::vector<double> lb_delay, lb_aoa;
  for (const MisspecifiedChannelBudget& c : channel_budgets_) {
    lb_delay.push_back(c.lb_delay_ns);
    lb_aoa.push_back(c.lb_aoa_deg);
  }
  m["reference_path_delay_lb_ns"] = percentileSummary(lb_delay);
  m["reference_path_aoa_az_lb_deg"] = percentileSummary(lb_aoa);
  // The share of bounded steps on which an estimator's error is below the LB, and its p50
  // over the LB's p50.
  ordered_json below = ordered_json::object(), ratio = ordered_json::object();
  std::vector<double> lbs = column(&MisspecifiedStepBudget::lb_m);
  std::sort(lbs.begin(), lbs.end());
  const double lb50 = lbs.empty() ? kNaN : tracker::percentileOfSorted(lbs, 50);
  for (int i = 0; i < kBudgetEstimators; ++i) {
    int n = 0, under = 0;
    std::vector<double> err;
    for (const MisspecifiedStepBudget& b : budgets_) {
      const double e = b.estimator_m[static_cast<std::size_t>(i)];
      if (!std::isfinite(e)) continue;
      ++n;
      under += e < b.lb_m ? 1 : 0;
      err.push_back(e);
    }
    if (n == 0) continue;
    std::sort(err.begin(), err.end());
    below[kBudgetEstimatorNames[i]] = static_cast<double>(under) / n;
    ratio[kBudgetEstimatorNames[i]] = tracker::percentileOfSorted(err, 50) / lb50;
  }
  m["share_of_steps_below_lb"] = below;
  m["error_p50_over_lb_p50"] = ratio;
  m["ms_per_computed_step"] = computed_ > 0 ? computed_ms_ / computed_ : 0.0;

  // Error budget: RMS of each part over the bounded steps, and the parts' quadrature sum over
  // the measured RMS (1 when the parts are uncorrelated and explain the error).
  ordered_json& b = (*summary)["error_budget"];
  ordered_json& pos = b["position_m"];
  const double model_rms = rms(column(&MisspecifiedStepBudget::model_m)),
               grid_rms = rms(column(&MisspecifiedStepBudget::grid_m)),
               noise_rms = rms(column(&MisspecifiedStepBudget::noise_m)),
               mcrb_rms = rms(column(&MisspecifiedStepBudget::mcrb_m));
  for (int i = 0; i < kBudgetEstimators; ++i) {
    std::vector<double> err, loc, mo, gr, no;
    for (const MisspecifiedStepBudget& x : budgets_) {
      if (!std::isfinite(x.estimator_m[static_cast<std::size_t>(i)])) continue;
      err.push_back(x.estimator_m[static_cast<std::size_t>(i)]);
      loc.push_back(x.localisation_m[static_cast<std::size_t>(i)]);
      mo.push_back(x.model_m);
      gr.push_back(x.grid_m);
      no.push_back(x.noise_m);
    }
    if (err.empty()) continue;
    ordered_json& e = pos[kBudgetEstimatorNames[i]];
    e["steps"] = static_cast<int>(err.size());
    e["measured_rms"] = rms(err);
    e["model_limit_rms"] = rms(mo);
    e["grid_greedy_rms"] = rms(gr);
    e["noise_rms"] = rms(no);
    e["localisation_rms"] = rms(loc);
    const double q =
        std::sqrt(rms(mo) * rms(mo) + rms(gr) * rms(gr) + rms(no) * rms(no) + rms(loc) * rms(loc));
    e["quadrature_sum"] = q;
    e["quadrature_sum_over_measured"] = q / rms(err);
  }
  pos["all_steps"] = {{"model_limit_rms", model_rms},
                      {"grid_greedy_rms", grid_rms},
                      {"noise_rms", noise_rms},
                      {"mcrb_rms", mcrb_rms}};
  const auto channel_part =
      [&](double MisspecifiedChannelBudget::*measured, double MisspecifiedChannelBudget::*mo,
          double MisspecifiedChannelBudget::*gr, double MisspecifiedChannelBudget::*no) {
        std::vector<double> e, a, g, n;
        for (const MisspecifiedChannelBudget& c : channel_budgets_) {
          e.push_back(c.*measured);
          a.push_back(c.*mo);
          g.push_back(c.*gr);
          n.push_back(c.*no);
        }
        ordered_json j;
        j["reference_paths"] = static_cast<int>(e.size());
        j["measured_rms"] = rms(e);
        j["model_limit_rms"] = rms(a);
        j["grid_greedy_rms"] = rms(g);
        j["noise_rms"] = rms(n);
        const double q = std::sqrt(rms(a) * rms(a) + rms(g) * rms(g) + rms(n) * rms(n));
        j["quadrature_sum_over_measured"] = q / rms(e);
        return j;
      };
  b["reference_path_delay_ns"] = channel_part(
      &MisspecifiedChannelBudget::measured_delay_ns, &MisspecifiedChannelBudget::model_delay_ns,
      &MisspecifiedChannelBudget::grid_delay_ns, &MisspecifiedChannelBudget::noise_delay_ns);
  std::vector<double> mcrb_delay;
  for (const MisspecifiedChannelBudget& c : channel_budgets_) mcrb_delay.push_back(c.mcrb_delay_ns);
  b["reference_path_delay_ns"]["mcrb_rms"] = rms(mcrb_delay);
  b["reference_path_aoa_az_deg"] = channel_part(
      &MisspecifiedChannelBudget::measured_aoa_deg, &MisspecifiedChannelBudget::model_aoa_deg,
      &MisspecifiedChannelBudget::grid_aoa_deg, &MisspecifiedChannelBudget::noise_aoa_deg);

  ordered_json& g = (*summary)["channel_gospa"];
  g["cutoff"] = options_.gospa.cutoff;
  g["order"] = options_.gospa.order;
  g["alpha"] = 2;
  g["delay_scale_ns"] = options_.gospa.distance.delay_scale_s * 1e9;
  g["aoa_scale_deg"] = radToDeg(options_.gospa.distance.aoa_scale_rad);
  g["aod_scale_deg"] = radToDeg(options_.gospa.distance.aod_scale_rad);
  g["strong_path_range_db"] = options_.strong_path_range_db;
  g["array_steps"] = static_cast<int>(gospa_.size());
  g["gospa"] = percentileSummary(gospa_);
  g["assigned_rms_distance"] = percentileSummary(gospa_localisation_rms_);
  g["missed_strong_paths"] = percentileSummary(gospa_missed_);
  g["false_paths"] = percentileSummary(gospa_false_);
  g["assigned_delay_error_ns"] = percentileSummary(gospa_delay_ns_);
  g["assigned_aoa_az_error_deg"] = percentileSummary(gospa_aoa_az_deg_);
  g["assigned_aod_az_error_deg"] = percentileSummary(gospa_aod_az_deg_);
}

}  // namespace canyon::cosim
