#include "tracker/localization/PathSelection.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tracker/common/OptionCheck.h"
#include "tracker/fmomp/ChannelEstimate.h"

namespace canyon::tracker {

const char* toString(HeightRule rule) {
  switch (rule) {
    case HeightRule::kOff:
      return "off";
    case HeightRule::kPaper:
      return "paper";
    case HeightRule::kConsistency:
      return "consistency";
  }
  return "unknown";
}

const char* toString(PathRejection reason) {
  switch (reason) {
    case PathRejection::kSelected:
      return "selected";
    case PathRejection::kBelowGainThreshold:
      return "below_gain_threshold";
    case PathRejection::kBelowStrongest:
      return "below_strongest";
    case PathRejection::kHeightRule:
      return "height_rule";
  }
  return "unknown";
}

namespace {

bool fail(std::string* why, const char* field, double value, const char* range) {
  return detail::failOption(why, "PathSelectionOptions", field, value, range);
}

}  // namespace

bool PathSelectionOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(min_gain_abs) && min_gain_abs >= 0.0))
    return fail(why, "min_gain_abs", min_gain_abs, "finite and >= 0");
  if (!(max_below_strongest_db > 0.0))
    return fail(why, "max_below_strongest_db", max_below_strongest_db, "> 0 (dB) or inf");
  if (!std::isfinite(min_scatter_distance_m))
    return fail(why, "min_scatter_distance_m", min_scatter_distance_m, "finite (m; < 0: [r_B]_3)");
  if (!(std::isfinite(height_tolerance_m) && height_tolerance_m >= 0.0))
    return fail(why, "height_tolerance_m", height_tolerance_m, "finite and >= 0 (m)");
  if (!(std::isfinite(degenerate_denominator) && degenerate_denominator > 0.0))
    return fail(why, "degenerate_denominator", degenerate_denominator, "finite and > 0");
  return true;
}

HeightRuleEvaluation evaluateHeightRule(const GlobalPath& path, double c_t_off_m,
                                        const LocalizationGeometry& geometry,
                                        const PathSelectionOptions& options) {
  HeightRuleEvaluation e;
  const double z_b = geometry.bsHeight_m();
  const double h_v = geometry.egoHeight_m();
  const double d_min = options.min_scatter_distance_m < 0.0 ? z_b : options.min_scatter_distance_m;
  // R_l = v_c (t-hat_l + t-hat_off), eq. (time_formu), with t-hat_l = delay_rx.
  e.range_m = path.pseudo_range_m + c_t_off_m;
  // d^theta_l = ([phi]_3 R + [r_B]_3 - h_v) / ([phi]_3 + [theta]_3)   (Sec. III-C)
  e.numerator_m = path.phi.z() * e.range_m + z_b - h_v;
  e.denominator = path.phi.z() + path.theta.z();
  switch (options.height_rule) {
    case HeightRule::kOff:
      e.pass = true;
      e.degenerate = std::abs(e.denominator) < options.degenerate_denominator;
      e.d_theta_m = e.degenerate ? 0.5 * e.range_m : e.numerator_m / e.denominator;
      return e;
    case HeightRule::kPaper: {
      // Literal rule: discard if d-hat <= [r_B]_3 (d_min). A LOS-like path (D ~ 0) gets the
      // paper's pseudo scattering point in the middle of the path.
      e.degenerate = std::abs(e.denominator) < options.degenerate_denominator;
      e.d_theta_m = e.degenerate ? 0.5 * e.range_m : e.numerator_m / e.denominator;
      e.residual_m = 0.0;
      e.pass = e.d_theta_m > d_min;
      return e;
    }
    case HeightRule::kConsistency: {
      // min over d in [d_min, R] of |d D - N|: the z row of eq. (geo_formu) with eq.
      // (time_formu) substituted, for the best physically possible scatter distance.
      const double lo = d_min, hi = e.range_m;
      e.degenerate = std::abs(e.denominator) < 1e-12;
      if (!(hi > lo)) {  // the path is shorter than the closest allowed scatterer
        e.d_theta_m = e.degenerate ? 0.5 * e.range_m : e.numerator_m / e.denominator;
        e.residual_m = std::numeric_limits<double>::infinity();
        e.pass = false;
        return e;
      }
      double d_best;
      if (e.degenerate) {
        d_best = 0.5 * (lo + hi);
        e.d_theta_m = 0.5 * e.range_m;
      } else {
        e.d_theta_m = e.numerator_m / e.denominator;
        d_best = std::clamp(e.d_theta_m, lo, hi);
      }
      e.residual_m = std::abs(d_best * e.denominator - e.numerator_m);
      e.pass = e.residual_m <= options.height_tolerance_m;
      return e;
    }
  }
  return e;
}

PathSelection selectPaths(const std::vector<GlobalPath>& paths, double c_t_off_m,
                          const LocalizationGeometry& geometry,
                          const PathSelectionOptions& options) {
  PathSelection result;
  result.decisions.reserve(paths.size());
  result.height_rule_applied = options.height_rule != HeightRule::kOff && std::isfinite(c_t_off_m);
  double strongest_db = -std::numeric_limits<double>::infinity();
  for (const GlobalPath& p : paths) strongest_db = std::max(strongest_db, p.gain_db);
  for (const GlobalPath& p : paths) {
    PathDecision d;
    d.source_index = p.source_index;
    if (p.gain_abs <= options.min_gain_abs) {  // |alpha_l| <= |alpha_th|
      d.reason = PathRejection::kBelowGainThreshold;
    } else if (p.gain_db < strongest_db - options.max_below_strongest_db) {
      d.reason = PathRejection::kBelowStrongest;
    } else if (result.height_rule_applied) {
      d.height = evaluateHeightRule(p, c_t_off_m, geometry, options);
      if (!d.height.pass) d.reason = PathRejection::kHeightRule;
    }
    if (d.reason == PathRejection::kSelected) result.selected.push_back(p);
    result.decisions.push_back(d);
  }
  return result;
}

std::vector<LocalizationPath> localizationPathsFromEstimate(const ArrayChannelEstimate& estimate,
                                                            int array, bool detected_only) {
  std::vector<LocalizationPath> out;
  if (estimate.status != FMompStatus::kOk && estimate.status != FMompStatus::kNoPathDetected)
    return out;
  out.reserve(estimate.paths.size());
  for (const PathEstimate& p : estimate.paths) {
    if (detected_only && !p.detected) continue;
    const double gain_abs = std::abs(p.gain);
    if (!(gain_abs > 0.0)) continue;
    LocalizationPath lp;
    lp.gain_abs = gain_abs;
    lp.delay_rx_s = p.delay_rx_s;
    lp.aoa_array_local = p.aoa_local;
    lp.aod_bs_local = p.aod_local;
    lp.array = array;
    out.push_back(lp);
  }
  return out;
}

std::vector<LocalizationPath> localizationPathsFromEstimates(
    const std::vector<ArrayChannelEstimate>& estimates, bool detected_only) {
  std::vector<LocalizationPath> out;
  for (size_t a = 0; a < estimates.size(); ++a) {
    std::vector<LocalizationPath> one =
        localizationPathsFromEstimate(estimates[a], static_cast<int>(a), detected_only);
    out.insert(out.end(), one.begin(), one.end());
  }
  return out;
}

}  // namespace canyon::tracker
