#include "tracker/localization/WlsLocalizer.h"
#include "tracker/common/OptionCheck.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include <Eigen/SVD>

namespace canyon::tracker {

const char* toString(WlsStatus status) {
  switch (status) {
    case WlsStatus::kOk:
      return "ok";
    case WlsStatus::kNoOrientation:
      return "no_orientation";
    case WlsStatus::kTooFewPaths:
      return "too_few_paths";
    case WlsStatus::kIllConditioned:
      return "ill_conditioned";
    case WlsStatus::kInconsistent:
      return "inconsistent";
    case WlsStatus::kImplausible:
      return "implausible";
  }
  return "unknown";
}

namespace {

// Redundancy (equations minus unknowns) the system must keep after an outlier removal, so
// that the remaining residuals still say something.
constexpr int kMinRedundancyAfterRemoval = 2;

int numUnknowns(const std::vector<GlobalPath>& paths, double los_tolerance) {
  int n = 3;
  for (const GlobalPath& p : paths)
    if ((p.theta + p.phi).norm() >= los_tolerance) ++n;
  return n;
}

WlsFix noFix(WlsStatus status, std::string reason) {
  WlsFix f;
  f.status = status;
  f.reason = std::move(reason);
  return f;
}

}  // namespace

bool WlsOptions::IsValid(std::string* why) const {
  constexpr const char* kP = "WlsOptions";
  if (single_array_index < 0 || single_array_index >= radio::kNumEgoArrays)
    return detail::failOption(why, kP, "single_array_index", single_array_index, "in [0, 4)");
  if (!(std::isfinite(weight_epsilon_db) && weight_epsilon_db > 0.0))
    return detail::failOption(why, kP, "weight_epsilon_db", weight_epsilon_db,
                              "finite and > 0 (dB)");
  if (!(los_column_tolerance >= 0.0 && los_column_tolerance < 1.0))
    return detail::failOption(why, kP, "los_column_tolerance", los_column_tolerance, "in [0, 1)");
  if (min_paths < 1) return detail::failOption(why, kP, "min_paths", min_paths, ">= 1");
  if (!(max_condition_number > 1.0))
    return detail::failOption(why, kP, "max_condition_number", max_condition_number, "> 1");
  if (!(max_position_dop > 0.0))
    return detail::failOption(why, kP, "max_position_dop", max_position_dop, "> 0 or inf");
  if (!(std::isfinite(max_path_residual_m) && max_path_residual_m > 0.0))
    return detail::failOption(why, kP, "max_path_residual_m", max_path_residual_m,
                              "finite and > 0 (m)");
  if (max_outlier_removals < 0)
    return detail::failOption(why, kP, "max_outlier_removals", max_outlier_removals, ">= 0");
  if (!(max_residual_rms_m > 0.0))
    return detail::failOption(why, kP, "max_residual_rms_m", max_residual_rms_m, "> 0 (m) or inf");
  if (!plausible_region.IsValid(why, kP)) return false;
  if (!(std::isfinite(max_abs_c_t_off_m) && max_abs_c_t_off_m > 0.0))
    return detail::failOption(why, kP, "max_abs_c_t_off_m", max_abs_c_t_off_m,
                              "finite and > 0 (m)");
  return true;
}

WlsLocalizer::WlsLocalizer(LocalizationGeometry geometry, WlsOptions options)
    : geometry_(std::move(geometry)), options_(std::move(options)) {
  detail::requireValid(options_, "WlsLocalizer");
}

WlsSystem WlsLocalizer::buildSystem(const std::vector<GlobalPath>& paths) const {
  const int num_paths = static_cast<int>(paths.size());
  WlsSystem s;
  s.d_column.assign(paths.size(), -1);
  int n = 3;
  for (int l = 0; l < num_paths; ++l) {
    const GlobalPath& p = paths[static_cast<size_t>(l)];
    if ((p.theta + p.phi).norm() >= options_.los_column_tolerance) s.d_column[l] = n++;
  }
  s.B = Eigen::MatrixXd::Zero(3 * num_paths, n);
  s.b = Eigen::VectorXd::Zero(3 * num_paths);
  s.path_weights = Eigen::VectorXd::Ones(num_paths);

  // w_l = |alpha_l|_dB - min_l |alpha_l|_dB + eps   (Sec. IV-B)
  if (options_.use_gain_weights && num_paths > 0) {
    double min_db = std::numeric_limits<double>::infinity();
    for (const GlobalPath& p : paths) min_db = std::min(min_db, p.gain_db);
    for (int l = 0; l < num_paths; ++l)
      s.path_weights(l) =
          paths[static_cast<size_t>(l)].gain_db - min_db + options_.weight_epsilon_db;
  }

  const Eigen::Vector3d& r_b = geometry_.bs.position_world_m;
  const double h_v = geometry_.egoHeight_m();
  for (int l = 0; l < num_paths; ++l) {
    const GlobalPath& p = paths[static_cast<size_t>(l)];
    const int row = 3 * l;
    // B_l = [[I_2; 0], -phi_l, (theta_l + phi_l) in column d_l]   (eq. loc_WLS)
    s.B(row, 0) = 1.0;
    s.B(row + 1, 1) = 1.0;
    s.B.block<3, 1>(row, 2) = -p.phi;
    if (s.d_column[l] >= 0) s.B.block<3, 1>(row, s.d_column[l]) = p.theta + p.phi;
    // b_l = r_B - [R(varpi) o_a; h_v] + v_c t_l phi_l   (eq. loc_WLS, array offset added)
    const Eigen::Vector3d array_part(p.array_offset_world_m.x(), p.array_offset_world_m.y(), h_v);
    s.b.segment<3>(row) = r_b - array_part + p.pseudo_range_m * p.phi;
  }
  return s;
}

WlsFix WlsLocalizer::solve(const std::vector<GlobalPath>& selected) const {
  std::vector<GlobalPath> active;
  active.reserve(selected.size());
  for (const GlobalPath& p : selected) {
    if (options_.array_mode == WlsArrayMode::kSingleArray && p.array != options_.single_array_index)
      continue;
    active.push_back(p);
  }

  std::vector<int> removed;
  for (;;) {
    const int num_paths = static_cast<int>(active.size());
    if (num_paths < options_.min_paths) {
      WlsFix f = noFix(WlsStatus::kTooFewPaths, std::to_string(num_paths) + " path(s), need " +
                                                    std::to_string(options_.min_paths));
      f.rejected_outliers = removed;
      return f;
    }
    const WlsSystem sys = buildSystem(active);
    const int n = static_cast<int>(sys.B.cols());
    if (sys.B.rows() < n) {
      WlsFix f = noFix(WlsStatus::kTooFewPaths, std::to_string(sys.B.rows()) + " equations for " +
                                                    std::to_string(n) + " unknowns (" +
                                                    std::to_string(num_paths) + " path(s))");
      f.rejected_outliers = removed;
      return f;
    }
    // Weighted system diag(w) B o = diag(w) b   (eq. loc_WLS)
    Eigen::VectorXd row_w(3 * num_paths);
    for (int l = 0; l < num_paths; ++l) row_w.segment<3>(3 * l).setConstant(sys.path_weights(l));
    const Eigen::MatrixXd a = row_w.asDiagonal() * sys.B;
    const Eigen::VectorXd c = row_w.cwiseProduct(sys.b);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& sv = svd.singularValues();
    const double s_max = sv(0), s_min = sv(sv.size() - 1);
    if (!(s_max > 0.0) || !(s_min > 1e-12 * s_max)) {
      WlsFix f = noFix(WlsStatus::kIllConditioned,
                       "rank deficient system (" + std::to_string(num_paths) + " paths)");
      f.rejected_outliers = removed;
      return f;
    }
    const double cond = s_max / s_min;
    if (cond > options_.max_condition_number) {
      std::ostringstream os;
      os << "condition number " << cond << " > " << options_.max_condition_number;
      WlsFix f = noFix(WlsStatus::kIllConditioned, os.str());
      f.condition_number = cond;
      f.rejected_outliers = removed;
      return f;
    }
    const Eigen::VectorXd o = svd.solve(c);
    const Eigen::VectorXd r = sys.B * o - sys.b;  // unweighted residual, m

    // Per-path residuals and the outlier measure max(||r_l||, -d_l).
    WlsFix fix;
    fix.used.resize(active.size());
    double sum_sq = 0.0, worst = -1.0;
    int worst_l = -1;
    for (int l = 0; l < num_paths; ++l) {
      WlsPathUse& u = fix.used[static_cast<size_t>(l)];
      u.source_index = active[static_cast<size_t>(l)].source_index;
      u.array = active[static_cast<size_t>(l)].array;
      u.weight = sys.path_weights(l);
      u.los = sys.d_column[l] < 0;
      u.d_theta_m = u.los ? 0.0 : o(sys.d_column[l]);
      u.residual_m = r.segment<3>(3 * l).norm();
      sum_sq += u.residual_m * u.residual_m;
      const double violation = std::max(u.residual_m, -u.d_theta_m);
      if (violation > worst) {
        worst = violation;
        worst_l = l;
      }
    }
    fix.residual_rms_m = std::sqrt(sum_sq / num_paths);

    if (options_.reject_outliers && worst > options_.max_path_residual_m &&
        static_cast<int>(removed.size()) < options_.max_outlier_removals && num_paths >= 3) {
      std::vector<GlobalPath> reduced = active;
      reduced.erase(reduced.begin() + worst_l);
      const int n_reduced = numUnknowns(reduced, options_.los_column_tolerance);
      if (3 * static_cast<int>(reduced.size()) - n_reduced >= kMinRedundancyAfterRemoval) {
        removed.push_back(active[static_cast<size_t>(worst_l)].source_index);
        active = std::move(reduced);
        continue;
      }
    }

    fix.rejected_outliers = removed;
    fix.condition_number = cond;
    // o = V S^-1 U^T diag(w) b: with iid unit noise on b, cov(o) = G G^T, G = V S^-1 U^T diag(w).
    {
      const Eigen::MatrixXd g = svd.matrixV() * sv.cwiseInverse().asDiagonal() *
                                svd.matrixU().transpose() * row_w.asDiagonal();
      fix.position_dop = std::sqrt(g.topRows<2>().squaredNorm());
      fix.position_covariance_unit = g.topRows<2>() * g.topRows<2>().transpose();
    }
    fix.num_paths = num_paths;
    fix.num_unknowns = n;
    const Eigen::Vector2d position(o(0), o(1));
    const double c_t_off = o(2);
    if (!(fix.position_dop <= options_.max_position_dop)) {
      std::ostringstream os;
      os << "position DOP " << fix.position_dop << " > " << options_.max_position_dop;
      fix.status = WlsStatus::kIllConditioned;
      fix.reason = os.str();
      return fix;
    }
    if (fix.residual_rms_m > options_.max_residual_rms_m) {
      std::ostringstream os;
      os << "residual RMS " << fix.residual_rms_m << " m > " << options_.max_residual_rms_m;
      fix.status = WlsStatus::kInconsistent;
      fix.reason = os.str();
      return fix;
    }
    if (!position.allFinite() || !std::isfinite(c_t_off) ||
        !options_.plausible_region.contains(position)) {
      std::ostringstream os;
      os << "fix (" << position.x() << ", " << position.y() << ") outside the plausible region";
      fix.status = WlsStatus::kImplausible;
      fix.reason = os.str();
      return fix;
    }
    if (std::abs(c_t_off) > options_.max_abs_c_t_off_m) {
      std::ostringstream os;
      os << "|v_c t_off| = " << std::abs(c_t_off) << " m > " << options_.max_abs_c_t_off_m;
      fix.status = WlsStatus::kImplausible;
      fix.reason = os.str();
      return fix;
    }
    fix.status = WlsStatus::kOk;
    fix.position_m = position;
    fix.c_t_off_m = c_t_off;                    // [o]_3 = v_c t_off
    fix.t_off_s = c_t_off / kSpeedOfLight_mps;  // t_off = [o]_3 / v_c
    fix.clock_error_s = -fix.t_off_s;
    return fix;
  }
}

// ------------------------------------------------------------------------------------------

bool SingleShotOptions::IsValid(std::string* why) const {
  if (!selection.IsValid(why)) return false;
  if (!wls.IsValid(why)) return false;
  std::string inner;
  if (!clock.IsValid(&inner)) {
    if (why != nullptr) *why = "SingleShotOptions::clock: " + inner;
    return false;
  }
  if (clock_follow_after_rejections < 1)
    return detail::failOption(why, "SingleShotOptions", "clock_follow_after_rejections",
                              clock_follow_after_rejections, ">= 1");
  if (!(clock_gate_m > 0.0))
    return detail::failOption(why, "SingleShotOptions", "clock_gate_m", clock_gate_m,
                              "> 0 (m) or inf");
  if (!(clock_gate_growth_mps >= 0.0 && std::isfinite(clock_gate_growth_mps)))
    return detail::failOption(why, "SingleShotOptions", "clock_gate_growth_mps",
                              clock_gate_growth_mps, "finite and >= 0 (m/s)");
  if (clock_confirm_fixes < 1)
    return detail::failOption(why, "SingleShotOptions", "clock_confirm_fixes", clock_confirm_fixes,
                              ">= 1");
  if (reacquire_after_no_fix < 1)
    return detail::failOption(why, "SingleShotOptions", "reacquire_after_no_fix",
                              reacquire_after_no_fix, ">= 1");
  return true;
}

SingleShotLocalizer::SingleShotLocalizer(LocalizationGeometry geometry, SingleShotOptions options)
    : geometry_(std::move(geometry)),
      options_(std::move(options)),
      wls_(geometry_, options_.wls),
      clock_((detail::requireValid(options_, "SingleShotLocalizer"), options_.clock)) {}

void SingleShotLocalizer::reset() {
  clock_.reset();
  no_fix_streak_ = 0;
  consistent_fixes_ = 0;
  rejected_streak_ = 0;
}

double SingleShotLocalizer::predictedCTOff_m(double time_s) const {
  if (!clock_.initialised()) return std::numeric_limits<double>::quiet_NaN();
  return clock_.predict_m(time_s);
}

SingleShotResult SingleShotLocalizer::step(double time_s,
                                           const std::vector<LocalizationPath>& paths,
                                           const OrientationInput& orientation) {
  SingleShotResult out;
  const CompensationResult comp = compensateOrientation(paths, orientation, geometry_);
  if (!comp.ok) {
    out.fix = noFix(WlsStatus::kNoOrientation, comp.reason);
    return out;
  }
  out.heading_used_rad = comp.heading_used_rad;

  if (!clock_.initialised()) {
    // Initial access: v_c t_off from a WLS without the height rule (it is an unknown there),
    // then the paper's selection with that offset.
    out.initial_access = true;
    PathSelectionOptions no_height = options_.selection;
    no_height.height_rule = HeightRule::kOff;
    const PathSelection first =
        selectPaths(comp.paths, std::numeric_limits<double>::quiet_NaN(), geometry_, no_height);
    WlsOptions robust = options_.wls;
    robust.reject_outliers = true;
    const WlsFix fix0 = WlsLocalizer(geometry_, robust).solve(first.selected);
    if (!fix0.ok()) {
      out.fix = fix0;
      out.fix.reason = "initial access: " + fix0.reason;
      out.selection = first;
      return out;
    }
    out.height_rule_c_t_off_m = fix0.c_t_off_m;
  } else {
    out.height_rule_c_t_off_m = predictedCTOff_m(time_s);
  }

  out.selection = selectPaths(comp.paths, out.height_rule_c_t_off_m, geometry_, options_.selection);
  out.fix = wls_.solve(out.selection.selected);
  if (out.fix.ok() && clock_.initialised()) {
    const double jump_m = std::abs(out.fix.c_t_off_m - out.height_rule_c_t_off_m);
    // The gate widens with the time since its reference.
    const auto gate_after = [&](double since_s) {
      return options_.clock_gate_m + options_.clock_gate_growth_mps * (time_s - since_s);
    };
    const double gate_m = gate_after(clock_.lastTime_s());
    // Gated fixes that agree with one another: the prediction, not they, is wrong.
    const bool agrees_with_rejected =
        rejected_streak_ > 0 &&
        std::abs(out.fix.c_t_off_m - rejected_c_t_off_m_) <= gate_after(rejected_time_s_);
    if (jump_m <= gate_m) {
      ++consistent_fixes_;
      rejected_streak_ = 0;
    } else if (consistent_fixes_ < options_.clock_confirm_fixes) {
      consistent_fixes_ = 0;  // not confirmed yet: follow the jump
      clock_.initialise(time_s, out.fix.c_t_off_m);
    } else if (agrees_with_rejected &&
               rejected_streak_ + 1 >= options_.clock_follow_after_rejections) {
      consistent_fixes_ = 0;  // follow: the clock restarts from this fix
      rejected_streak_ = 0;
      clock_.initialise(time_s, out.fix.c_t_off_m);
    } else {
      rejected_streak_ = agrees_with_rejected ? rejected_streak_ + 1 : 1;
      rejected_time_s_ = time_s;
      rejected_c_t_off_m_ = out.fix.c_t_off_m;
      std::ostringstream os;
      os << "clock offset " << jump_m << " m from the prediction (gate " << gate_m << " m)";
      out.fix.status = WlsStatus::kInconsistent;
      out.fix.reason = os.str();
      // As for every other failure: no position or clock unless kOk.
      out.fix.position_m.setZero();
      out.fix.c_t_off_m = out.fix.t_off_s = out.fix.clock_error_s = 0.0;
    }
  }

  if (out.fix.ok()) {
    // The Kalman update of the clock predictor used by the next height rule and gate.
    if (!clock_.initialised()) {
      clock_.initialise(time_s, out.fix.c_t_off_m);
    } else if (clock_.lastTime_s() < time_s) {
      clock_.update(time_s, out.fix.c_t_off_m);
    }
    no_fix_streak_ = 0;
  } else if (clock_.initialised() && ++no_fix_streak_ >= options_.reacquire_after_no_fix) {
    reset();  // the next step re-acquires the clock offset
  }
  out.clock_confirmed = out.fix.ok() && consistent_fixes_ >= options_.clock_confirm_fixes;
  return out;
}

}  // namespace canyon::tracker
