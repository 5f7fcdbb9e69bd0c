#include "tracker/localization/FusedPose.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "channel/radio/Ura.h"
#include "tracker/common/OptionCheck.h"
#include "tracker/localization/LocalizationMetrics.h"
#include "tracker/localization/OrientationCompensation.h"

namespace canyon::tracker {

const char* toString(FusedLoss loss) {
  switch (loss) {
    case FusedLoss::kNone:
      return "none";
    case FusedLoss::kHuber:
      return "huber";
    case FusedLoss::kCauchy:
      return "cauchy";
  }
  return "?";
}

bool FusedPoseOptions::IsValid(std::string* why) const {
  constexpr const char* kType = "FusedPoseOptions";
  using detail::failOption;
  using detail::positiveFinite;
  if (!positiveFinite(sigmas.range_m))
    return failOption(why, kType, "sigmas.range_m", sigmas.range_m, "finite and > 0 (m)");
  if (!positiveFinite(sigmas.aoa_rad))
    return failOption(why, kType, "sigmas.aoa_rad", sigmas.aoa_rad, "finite and > 0 (rad)");
  if (!positiveFinite(sigmas.aod_rad))
    return failOption(why, kType, "sigmas.aod_rad", sigmas.aod_rad, "finite and > 0 (rad)");
  if (!positiveFinite(loss_scale))
    return failOption(why, kType, "loss_scale", loss_scale, "finite and > 0 (sigma units)");
  if (max_iterations < 1) return failOption(why, kType, "max_iterations", max_iterations, ">= 1");
  if (!positiveFinite(initial_lambda))
    return failOption(why, kType, "initial_lambda", initial_lambda, "finite and > 0");
  if (!positiveFinite(function_tolerance))
    return failOption(why, kType, "function_tolerance", function_tolerance, "finite and > 0");
  if (!positiveFinite(step_tolerance))
    return failOption(why, kType, "step_tolerance", step_tolerance, "finite and > 0");
  if (!(los_angle_tolerance_rad > 0.0 && los_angle_tolerance_rad < kPi / 2.0))
    return failOption(why, kType, "los_angle_tolerance_rad", los_angle_tolerance_rad,
                      "in (0, pi/2) (rad)");
  if (!(outlier_probability > 0.0 && outlier_probability < 1.0))
    return failOption(why, kType, "outlier_probability", outlier_probability, "in (0, 1)");
  if (max_outlier_removals < 0)
    return failOption(why, kType, "max_outlier_removals", max_outlier_removals, ">= 0");
  if (min_paths < 1) return failOption(why, kType, "min_paths", min_paths, ">= 1");
  if (!(max_position_sd_m > 0.0))
    return failOption(why, kType, "max_position_sd_m", max_position_sd_m, "> 0 (m; inf: off)");
  return plausible_region.IsValid(why, kType);
}

double FusedPoseEstimate::position_sd_m() const {
  return std::sqrt(covariance(0, 0) + covariance(1, 1));
}

namespace {

const FusedPoseOptions& checked(const FusedPoseOptions& options) {
  detail::requireValid(options, "FusedPoseEstimator");
  return options;
}

/// rho(s) and rho'(s) of the loss on a path's squared whitened norm s.
struct Loss {
  FusedLoss kind;
  double k2;
  double rho(double s) const {
    switch (kind) {
      case FusedLoss::kNone:
        return s;
      case FusedLoss::kHuber:
        return s <= k2 ? s : 2.0 * std::sqrt(k2 * s) - k2;
      case FusedLoss::kCauchy:
        return k2 * std::log1p(s / k2);
    }
    return s;
  }
  double weight(double s) const {  // rho'(s)
    switch (kind) {
      case FusedLoss::kNone:
        return 1.0;
      case FusedLoss::kHuber:
        return s <= k2 ? 1.0 : std::sqrt(k2 / s);
      case FusedLoss::kCauchy:
        return 1.0 / (1.0 + s / k2);
    }
    return 1.0;
  }
};

using Matrix43 = Eigen::Matrix<double, 4, 3>;

/// The problem of one solve: measurements and the scatter point of each (LOS: unused).
struct Problem {
  std::vector<FusedPathMeasurement> m;
  std::vector<int> source;
  std::vector<Eigen::Vector3d> s;
  int numNlos() const {
    return static_cast<int>(
        std::count_if(m.begin(), m.end(), [](const FusedPathMeasurement& x) { return !x.los; }));
  }
  int numResiduals() const { return 5 * static_cast<int>(m.size()); }
  int numUnknowns() const { return 4 + 3 * numNlos(); }
};

/// Normal equations of the block-arrow system at one linearisation point.
struct Normal {
  Eigen::Matrix4d h_pp = Eigen::Matrix4d::Zero();
  Eigen::Vector4d g_p = Eigen::Vector4d::Zero();
  std::vector<Eigen::Matrix3d> h_ss;
  std::vector<Matrix43> h_ps;
  std::vector<Eigen::Vector3d> g_s;
};

class Solver {
 public:
  Solver(const LocalizationGeometry& g, const FusedPoseOptions& o)
      : g_(g), o_(o), loss_{o.loss, o.loss_scale * o.loss_scale} {}

  /// Squared whitened norms of every path (robust cost unless `plain`).
  double cost(const Problem& p, const FusedPoseVector& pose,
              const std::vector<Eigen::Vector3d>& s) const {
    double c = 0.0;
    for (std::size_t l = 0; l < p.m.size(); ++l) {
      const double n2 = fusedPathResidual(g_, o_.sigmas, p.m[l], pose, s[l]).squaredNorm();
      if (!std::isfinite(n2)) return std::numeric_limits<double>::infinity();
      c += loss_.rho(n2);
    }
    return 0.5 * c;
  }

  /// J^T W J and J^T W e with W the robust weights (or unit weights when `unit`).
  Normal normal(const Problem& p, const FusedPoseVector& pose, bool unit) const {
    Normal n;
    n.h_ss.assign(p.m.size(), Eigen::Matrix3d::Zero());
    n.h_ps.assign(p.m.size(), Matrix43::Zero());
    n.g_s.assign(p.m.size(), Eigen::Vector3d::Zero());
    FusedPoseJacobian jp;
    FusedScatterJacobian js;
    for (std::size_t l = 0; l < p.m.size(); ++l) {
      const FusedResidual e = fusedPathResidual(g_, o_.sigmas, p.m[l], pose, p.s[l], &jp, &js);
      const double w = unit ? 1.0 : loss_.weight(e.squaredNorm());
      n.h_pp += w * jp.transpose() * jp;
      n.g_p += w * jp.transpose() * e;
      if (!p.m[l].los) {
        n.h_ss[l] = w * js.transpose() * js;
        n.h_ps[l] = w * jp.transpose() * js;
        n.g_s[l] = w * js.transpose() * e;
      }
    }
    return n;
  }

  /// Damped step (H + lambda diag(H)) d = -g by the Schur complement over the scatter points;
  /// false when a block is singular.
  bool step(const Problem& p, const Normal& n, double lambda, Eigen::Vector4d* dp,
            std::vector<Eigen::Vector3d>* ds) const {
    Eigen::Matrix4d s = n.h_pp;
    s.diagonal() += lambda * n.h_pp.diagonal().cwiseMax(1e-12);
    Eigen::Vector4d rhs = -n.g_p;
    std::vector<Eigen::Matrix3d> inv(p.m.size());
    for (std::size_t l = 0; l < p.m.size(); ++l) {
      if (p.m[l].los) continue;
      Eigen::Matrix3d h = n.h_ss[l];
      h.diagonal() += lambda * n.h_ss[l].diagonal().cwiseMax(1e-12);
      Eigen::LLT<Eigen::Matrix3d> llt(h);
      if (llt.info() != Eigen::Success) return false;
      inv[l] = llt.solve(Eigen::Matrix3d::Identity());
      s -= n.h_ps[l] * inv[l] * n.h_ps[l].transpose();
      rhs += n.h_ps[l] * inv[l] * n.g_s[l];
    }
    Eigen::LDLT<Eigen::Matrix4d> ldlt(s);
    if (ldlt.info() != Eigen::Success) return false;
    *dp = ldlt.solve(rhs);
    if (!dp->allFinite()) return false;
    ds->assign(p.m.size(), Eigen::Vector3d::Zero());
    for (std::size_t l = 0; l < p.m.size(); ++l)
      if (!p.m[l].los) (*ds)[l] = -inv[l] * (n.g_s[l] + n.h_ps[l].transpose() * *dp);
    return true;
  }

  /// Levenberg-Marquardt from `pose` and p.s; updates both.
  void solve(Problem* p, FusedPoseVector* pose, FusedSummary* summary) const {
    double c = cost(*p, *pose, p->s);
    if (summary->iterations == 0) summary->initial_cost = c;
    double lambda = o_.initial_lambda;
    summary->converged = false;
    summary->reason = "no convergence in max_iterations";
    if (!std::isfinite(c)) {
      summary->reason = "non-finite cost at the start";
      summary->final_cost = c;
      return;
    }
    Eigen::Vector4d dp;
    std::vector<Eigen::Vector3d> ds;
    std::vector<Eigen::Vector3d> trial_s;
    for (int it = 0; it < o_.max_iterations; ++it) {
      ++summary->iterations;
      const Normal n = normal(*p, *pose, false);
      bool accepted = false;
      while (lambda < 1e12) {
        if (step(*p, n, lambda, &dp, &ds)) {
          const FusedPoseVector trial = *pose + dp;
          trial_s = p->s;
          for (std::size_t l = 0; l < ds.size(); ++l) trial_s[l] += ds[l];
          const double tc = cost(*p, trial, trial_s);
          if (tc <= c) {
            const double decrease = c - tc;
            *pose = trial;
            p->s = trial_s;
            lambda = std::max(lambda / 3.0, 1e-12);
            accepted = true;
            if (decrease <= o_.function_tolerance * c || dp.norm() <= o_.step_tolerance) {
              summary->converged = true;
              summary->reason = "converged";
            }
            c = tc;
            break;
          }
          if (dp.norm() <= o_.step_tolerance) {  // no decrease from a step this small: a minimum
            summary->converged = true;
            summary->reason = "converged (no decrease at the step tolerance)";
            break;
          }
        }
        lambda *= 4.0;
      }
      if (summary->converged) break;
      if (!accepted) {
        summary->reason = "no decrease with any damping";
        break;
      }
    }
    summary->final_cost = c;
  }

 private:
  const LocalizationGeometry& g_;
  const FusedPoseOptions& o_;
  Loss loss_;
};

/// Initial scatter point on the measured AoD at the distance the measured length gives (the
/// UKF's single-bounce formula), else the closest point of the AoD and AoA rays.
bool initialScatter(const Eigen::Vector3d& r_a, const Eigen::Vector3d& r_b,
                    const Eigen::Vector3d& theta, const Eigen::Vector3d& phi, double length_m,
                    Eigen::Vector3d* s) {
  const Eigen::Vector3d delta = r_a - r_b;
  const double den = 2.0 * (length_m - phi.dot(delta));
  if (den > 1e-6) {
    const double d_phi = (length_m * length_m - delta.squaredNorm()) / den;
    if (d_phi > 0.1 && d_phi < length_m) {
      *s = r_b + d_phi * phi;
      return true;
    }
  }
  // Closest points of r_b + t phi and r_a + u theta.
  const double b = phi.dot(theta);
  const double det = 1.0 - b * b;
  if (det < 1e-9) return false;
  const double t = (phi.dot(delta) - b * theta.dot(delta)) / det;
  const double u = (b * phi.dot(delta) - theta.dot(delta)) / det;
  if (!(t > 0.1 && u > 0.1)) return false;
  *s = 0.5 * (r_b + t * phi + r_a + u * theta);
  return true;
}

}  // namespace

FusedPoseEstimator::FusedPoseEstimator(LocalizationGeometry geometry, FusedPoseOptions options)
    : geometry_(std::move(geometry)), options_(checked(options)) {}

FusedPoseEstimate FusedPoseEstimator::solve(const std::vector<LocalizationPath>& paths,
                                            const FusedStart& start) const {
  FusedPoseEstimate out;
  FusedSummary& summary = out.summary;
  FusedPoseVector pose(start.position_m.x(), start.position_m.y(), start.heading_rad,
                       start.c_t_off_m);
  if (!pose.allFinite()) {
    summary.reason = "start not finite";
    return out;
  }

  // Classify (LOS: AoA within the tolerance of the reversed AoD, at the start heading) and
  // initialise the scatter points.
  Problem p;
  const Eigen::Vector3d& r_b = geometry_.bs.position_world_m;
  std::array<int, radio::kNumEgoArrays> los_of_array;
  los_of_array.fill(-1);
  const double cos_tol = std::cos(options_.los_angle_tolerance_rad);
  std::vector<bool> is_los(paths.size(), false), usable(paths.size(), false);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const LocalizationPath& lp = paths[i];
    if (lp.array < 0 || lp.array >= radio::kNumEgoArrays || !std::isfinite(lp.delay_rx_s) ||
        !std::isfinite(lp.aoa_array_local.az_rad) || !std::isfinite(lp.aoa_array_local.el_rad) ||
        !std::isfinite(lp.aod_bs_local.az_rad) || !std::isfinite(lp.aod_bs_local.el_rad))
      continue;
    usable[i] = true;
    const GlobalPath gp = toGlobalPath(lp, static_cast<int>(i), start.heading_rad, geometry_);
    if (-gp.theta.dot(gp.phi) < cos_tol) continue;
    is_los[i] = true;
    int& first = los_of_array[static_cast<std::size_t>(lp.array)];
    if (first < 0 || lp.delay_rx_s < paths[static_cast<std::size_t>(first)].delay_rx_s)
      first = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const LocalizationPath& lp = paths[i];
    if (!usable[i] ||
        (is_los[i] && los_of_array[static_cast<std::size_t>(lp.array)] != static_cast<int>(i))) {
      out.unused.push_back(static_cast<int>(i));
      continue;
    }
    FusedPathMeasurement m;
    m.array = lp.array;
    m.los = is_los[i];
    m.pseudo_range_m = kSpeedOfLight_mps * lp.delay_rx_s;
    m.aoa_array_local = lp.aoa_array_local;
    m.aod_bs_local = lp.aod_bs_local;
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    if (!m.los) {
      const GlobalPath gp = toGlobalPath(lp, static_cast<int>(i), start.heading_rad, geometry_);
      const Eigen::Vector3d r_a = fusedArrayPosition(geometry_, lp.array, pose);
      if (!initialScatter(r_a, r_b, gp.theta, gp.phi, m.pseudo_range_m + start.c_t_off_m, &s)) {
        out.unused.push_back(static_cast<int>(i));
        continue;
      }
    }
    p.m.push_back(m);
    p.source.push_back(static_cast<int>(i));
    p.s.push_back(s);
  }

  const Solver solver(geometry_, options_);
  const double q_los = chiSquareQuantile(options_.outlier_probability, 5);
  const double q_nlos = chiSquareQuantile(options_.outlier_probability, 2);
  for (int removal = 0;; ++removal) {
    summary.num_residuals = p.numResiduals();
    summary.num_unknowns = p.numUnknowns();
    if (static_cast<int>(p.m.size()) < options_.min_paths) {
      summary.reason = "too few paths (" + std::to_string(p.m.size()) + ")";
      return out;
    }
    if (summary.num_residuals <= summary.num_unknowns) {
      summary.reason = "no redundancy (" + std::to_string(summary.num_residuals) + " residuals, " +
                       std::to_string(summary.num_unknowns) + " unknowns)";
      return out;
    }
    solver.solve(&p, &pose, &summary);
    if (!summary.converged) return out;
    if (!options_.reject_outliers || removal >= options_.max_outlier_removals) break;
    // Worst path by its chi-square ratio; removed while the rest stays redundant.
    int worst = -1;
    double worst_ratio = 1.0;
    for (std::size_t l = 0; l < p.m.size(); ++l) {
      const double chi2 =
          fusedPathResidual(geometry_, options_.sigmas, p.m[l], pose, p.s[l]).squaredNorm();
      const double ratio = chi2 / (p.m[l].los ? q_los : q_nlos);
      if (ratio > worst_ratio) {
        worst_ratio = ratio;
        worst = static_cast<int>(l);
      }
    }
    if (worst < 0) break;
    const int left_residuals = summary.num_residuals - 5;
    const int left_unknowns = summary.num_unknowns - (p.m[worst].los ? 0 : 3);
    if (left_residuals <= left_unknowns) break;
    out.rejected.push_back(p.source[static_cast<std::size_t>(worst)]);
    p.m.erase(p.m.begin() + worst);
    p.source.erase(p.source.begin() + worst);
    p.s.erase(p.s.begin() + worst);
  }

  // Covariance of the pose: the Schur complement of the unit-weight J^T J.
  const Normal n = solver.normal(p, pose, true);
  Eigen::Matrix4d s = n.h_pp;
  for (std::size_t l = 0; l < p.m.size(); ++l) {
    if (p.m[l].los) continue;
    Eigen::LLT<Eigen::Matrix3d> llt(n.h_ss[l]);
    if (llt.info() != Eigen::Success) {
      summary.reason = "singular scatter block at the solution";
      return out;
    }
    s -= n.h_ps[l] * llt.solve(n.h_ps[l].transpose());
  }
  Eigen::LLT<Eigen::Matrix4d> llt(s);
  if (llt.info() != Eigen::Success) {
    summary.reason = "singular pose information at the solution";
    return out;
  }
  out.covariance = llt.solve(Eigen::Matrix4d::Identity());
  out.position_m = pose.head<2>();
  out.heading_rad = radio::wrapToPi(pose[2]);
  out.c_t_off_m = pose[3];
  for (std::size_t l = 0; l < p.m.size(); ++l) {
    FusedPathUse u;
    u.source_index = p.source[l];
    u.array = p.m[l].array;
    u.los = p.m[l].los;
    u.scatter_m = p.s[l];
    u.chi2 = fusedPathResidual(geometry_, options_.sigmas, p.m[l], pose, p.s[l]).squaredNorm();
    out.used.push_back(u);
  }
  if (!out.covariance.allFinite() || !(out.position_sd_m() <= options_.max_position_sd_m)) {
    summary.reason = "position sd above max_position_sd_m";
    return out;
  }
  if (!options_.plausible_region.contains(out.position_m)) {
    summary.reason = "position outside the plausible region";
    return out;
  }
  out.valid = true;
  return out;
}

}  // namespace canyon::tracker
