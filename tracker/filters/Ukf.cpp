#include "tracker/filters/Ukf.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>

#include "tracker/common/OptionCheck.h"
#include "tracker/localization/LocalizationMetrics.h"
#include "tracker/localization/OrientationCompensation.h"

namespace canyon::tracker {

const char* toString(UkfPathRole role) {
  switch (role) {
    case UkfPathRole::kNotSelected:
      return "not_selected";
    case UkfPathRole::kLos:
      return "los";
    case UkfPathRole::kSingleBounce:
      return "single_bounce";
    case UkfPathRole::kGated:
      return "gated";
    case UkfPathRole::kInvalidGeometry:
      return "invalid_geometry";
    case UkfPathRole::kUnused:
      return "unused";
    case UkfPathRole::kNearLos:
      return "near_los";
  }
  return "unknown";
}

namespace {

bool fail(std::string* why, const char* field, double value, const char* range) {
  return detail::failOption(why, "UkfOptions", field, value, range);
}

using detail::positiveFinite;

// Scaled unscented transform weights for dimension n.
struct UtWeights {
  double wm0 = 0.0;    ///< mean weight of the centre point
  double wc0 = 0.0;    ///< covariance weight of the centre point
  double wi = 0.0;     ///< weight of the other 2n points
  double scale = 0.0;  ///< sqrt(n + lambda)
};

UtWeights utWeights(int n, const UkfOptions& o) {
  const double lambda = o.ut_alpha * o.ut_alpha * (n + o.ut_kappa) - n;
  UtWeights w;
  w.wm0 = lambda / (n + lambda);
  w.wc0 = w.wm0 + (1.0 - o.ut_alpha * o.ut_alpha + o.ut_beta);
  w.wi = 1.0 / (2.0 * (n + lambda));
  w.scale = std::sqrt(n + lambda);
  return w;
}

// Columns: mean, mean + scale L e_i, mean - scale L e_i, L L^T = cov.
bool sigmaPoints(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov, double scale,
                 Eigen::MatrixXd* points) {
  const int n = static_cast<int>(mean.size());
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success) {
    const double jitter = 1e-12 * std::max(1.0, cov.trace());
    llt.compute(cov + jitter * Eigen::MatrixXd::Identity(n, n));
    if (llt.info() != Eigen::Success) return false;
  }
  const Eigen::MatrixXd l = llt.matrixL();
  points->resize(n, 2 * n + 1);
  points->col(0) = mean;
  for (int i = 0; i < n; ++i) {
    points->col(1 + i) = mean + scale * l.col(i);
    points->col(1 + n + i) = mean - scale * l.col(i);
  }
  return true;
}

// Difference a - b with the angle components wrapped.
Eigen::VectorXd difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                           const std::vector<bool>& angle) {
  Eigen::VectorXd d = a - b;
  for (size_t i = 0; i < angle.size(); ++i)
    if (angle[i]) d(static_cast<int>(i)) = radio::wrapToPi(d(static_cast<int>(i)));
  return d;
}

// Weighted mean of the columns, angle components averaged as wrapped offsets from column 0.
Eigen::VectorXd weightedMean(const Eigen::MatrixXd& cols, const UtWeights& w,
                             const std::vector<bool>& angle) {
  const Eigen::VectorXd ref = cols.col(0);
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(ref.size());
  for (int i = 0; i < cols.cols(); ++i)
    acc += (i == 0 ? w.wm0 : w.wi) * difference(cols.col(i), ref, angle);
  Eigen::VectorXd mean = ref + acc;
  for (size_t i = 0; i < angle.size(); ++i)
    if (angle[i]) mean(static_cast<int>(i)) = radio::wrapToPi(mean(static_cast<int>(i)));
  return mean;
}

const std::vector<bool>& stateAngles() {
  static const std::vector<bool> kAngles{false, false, false, true, false, false};
  return kAngles;
}

enum class UtOutcome { kUpdated, kGated, kInvalid };

// One unscented measurement update. The sigma points span [state; noise] with the noise
// N(0, noise_cov) entering h non-additively; `r` is the additive measurement noise.
// h(state, noise, &z) returns false when the model cannot be evaluated.
template <typename H>
UtOutcome unscentedUpdate(UkfState* x, UkfCovariance* p, const Eigen::MatrixXd& noise_cov,
                          const H& h, const Eigen::VectorXd& z, const Eigen::MatrixXd& r,
                          const std::vector<bool>& z_angles, double gate, const UkfOptions& o) {
  constexpr int n_x = kUkfStateSize;
  const int n_n = static_cast<int>(noise_cov.rows());
  const int n_a = n_x + n_n;
  const int m = static_cast<int>(z.size());
  Eigen::VectorXd mean_a = Eigen::VectorXd::Zero(n_a);
  mean_a.head<n_x>() = *x;
  Eigen::MatrixXd cov_a = Eigen::MatrixXd::Zero(n_a, n_a);
  cov_a.topLeftCorner<n_x, n_x>() = *p;
  if (n_n > 0) cov_a.bottomRightCorner(n_n, n_n) = noise_cov;
  const UtWeights w = utWeights(n_a, o);
  Eigen::MatrixXd sigma;
  if (!sigmaPoints(mean_a, cov_a, w.scale, &sigma)) return UtOutcome::kInvalid;

  Eigen::MatrixXd zs(m, sigma.cols());
  for (int i = 0; i < sigma.cols(); ++i) {
    const UkfState xi = sigma.col(i).head<n_x>();
    Eigen::VectorXd zi(m);
    if (!h(xi, Eigen::VectorXd(sigma.col(i).tail(n_n)), &zi) || !zi.allFinite())
      return UtOutcome::kInvalid;
    zs.col(i) = zi;
  }
  const Eigen::VectorXd z_mean = weightedMean(zs, w, z_angles);
  Eigen::MatrixXd s = r;
  Eigen::Matrix<double, n_x, Eigen::Dynamic> pxz = Eigen::MatrixXd::Zero(n_x, m);
  for (int i = 0; i < sigma.cols(); ++i) {
    const double wc = i == 0 ? w.wc0 : w.wi;
    const Eigen::VectorXd dz = difference(zs.col(i), z_mean, z_angles);
    const Eigen::VectorXd dx = difference(sigma.col(i).head<n_x>(), *x, stateAngles());
    s += wc * dz * dz.transpose();
    pxz += wc * dx * dz.transpose();
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(s);
  if (llt.info() != Eigen::Success) return UtOutcome::kInvalid;
  const Eigen::VectorXd nu = difference(z, z_mean, z_angles);
  const double nis = nu.dot(llt.solve(nu));
  if (nis > gate) return UtOutcome::kGated;
  // K = P_xz S^-1
  const Eigen::Matrix<double, n_x, Eigen::Dynamic> k = llt.solve(pxz.transpose()).transpose();
  *x += k * nu;
  (*x)(kUkfHeading) = radio::wrapToPi((*x)(kUkfHeading));
  *p -= k * s * k.transpose();
  *p = 0.5 * (*p + p->transpose());
  return UtOutcome::kUpdated;
}

// Ego array position r_a = [r_v + R(varpi) o_a; h_v] for a state.
Eigen::Vector3d arrayPosition(const UkfState& s, int array, const LocalizationGeometry& g) {
  return g.ego.worldPosition(array, Eigen::Vector2d(s(kUkfX), s(kUkfY)), s(kUkfHeading));
}

}  // namespace

bool UkfOptions::IsValid(std::string* why) const {
  if (!positiveFinite(accel_sd_mps2)) return fail(why, "accel_sd_mps2", accel_sd_mps2, "> 0");
  if (!positiveFinite(yaw_rate_sd_radps))
    return fail(why, "yaw_rate_sd_radps", yaw_rate_sd_radps, "> 0");
  if (!positiveFinite(gyro_sd_radps)) return fail(why, "gyro_sd_radps", gyro_sd_radps, "> 0");
  if (!positiveFinite(clock_offset_noise_m_per_sqrt_s))
    return fail(why, "clock_offset_noise_m_per_sqrt_s", clock_offset_noise_m_per_sqrt_s, "> 0");
  if (!positiveFinite(clock_drift_noise_mps_per_sqrt_s))
    return fail(why, "clock_drift_noise_mps_per_sqrt_s", clock_drift_noise_mps_per_sqrt_s, "> 0");
  if (!positiveFinite(range_sd_m)) return fail(why, "range_sd_m", range_sd_m, "> 0");
  if (!positiveFinite(aod_sd_rad)) return fail(why, "aod_sd_rad", aod_sd_rad, "> 0");
  if (!positiveFinite(aoa_sd_rad)) return fail(why, "aoa_sd_rad", aoa_sd_rad, "> 0");
  if (!positiveFinite(odometer_speed_sd_mps))
    return fail(why, "odometer_speed_sd_mps", odometer_speed_sd_mps, "> 0");
  if (!selection.IsValid(why)) return false;
  if (!(std::isfinite(min_single_bounce_excess_m) && min_single_bounce_excess_m >= 0.0))
    return fail(why, "min_single_bounce_excess_m", min_single_bounce_excess_m, ">= 0 (m)");
  if (!positiveFinite(los_angle_tolerance_rad))
    return fail(why, "los_angle_tolerance_rad", los_angle_tolerance_rad, "> 0");
  if (!(gate_probability > 0.0 && gate_probability <= 1.0))
    return fail(why, "gate_probability", gate_probability, "in (0, 1]");
  if (!(ut_alpha > 0.0 && ut_alpha <= 1.0)) return fail(why, "ut_alpha", ut_alpha, "in (0, 1]");
  if (!(ut_beta >= 0.0)) return fail(why, "ut_beta", ut_beta, ">= 0");
  if (!(kUkfStateSize + ut_kappa > 0.0)) return fail(why, "ut_kappa", ut_kappa, "> -6");
  return true;
}

BaderUkf::BaderUkf(LocalizationGeometry geometry, UkfOptions options)
    : geometry_(std::move(geometry)), options_(std::move(options)) {
  detail::requireValid(options_, "BaderUkf");
}

void BaderUkf::initialize(const UkfPrior& prior) {
  x_ << prior.position_m.x(), prior.position_m.y(), prior.speed_mps,
      radio::wrapToPi(prior.heading_rad), prior.c_t_off_m, prior.drift_mps;
  UkfState sd;
  sd << prior.position_sd_m, prior.position_sd_m, prior.speed_sd_mps, prior.heading_sd_rad,
      prior.c_t_off_sd_m, prior.drift_sd_mps;
  p_ = sd.cwiseProduct(sd).asDiagonal();
  initialized_ = true;
}

void BaderUkf::predict(double dt_s, const Odometry& odometry) {
  if (!initialized_ || !(dt_s > 0.0)) return;
  const bool gyro = odometry.yaw_rate_radps.has_value() && std::isfinite(*odometry.yaw_rate_radps);
  const double omega = gyro ? *odometry.yaw_rate_radps : 0.0;
  const UtWeights w = utWeights(kUkfStateSize, options_);
  Eigen::MatrixXd sigma;
  if (!sigmaPoints(x_, p_, w.scale, &sigma)) return;
  for (int i = 0; i < sigma.cols(); ++i) {
    const double v = sigma(kUkfV, i), c = std::cos(sigma(kUkfHeading, i)),
                 s = std::sin(sigma(kUkfHeading, i));
    sigma(kUkfX, i) += v * c * dt_s;
    sigma(kUkfY, i) += v * s * dt_s;
    sigma(kUkfHeading, i) += omega * dt_s;
    sigma(kUkfB, i) += sigma(kUkfBDot, i) * dt_s;
  }
  const UkfState mean = weightedMean(sigma, w, stateAngles());
  UkfCovariance p = UkfCovariance::Zero();
  for (int i = 0; i < sigma.cols(); ++i) {
    const UkfState d = difference(sigma.col(i), mean, stateAngles());
    p += (i == 0 ? w.wc0 : w.wi) * d * d.transpose();
  }
  // Q: G diag(sigma_a^2, sigma_w^2) G^T (Ekf.h) and the clock's integrated random walk.
  const double v = mean(kUkfV), c = std::cos(mean(kUkfHeading)), s = std::sin(mean(kUkfHeading));
  const double h = 0.5 * dt_s * dt_s;
  Eigen::Matrix<double, kUkfStateSize, 2> g = Eigen::Matrix<double, kUkfStateSize, 2>::Zero();
  g(kUkfX, 0) = h * c;
  g(kUkfY, 0) = h * s;
  g(kUkfV, 0) = dt_s;
  g(kUkfX, 1) = -v * h * s;
  g(kUkfY, 1) = v * h * c;
  g(kUkfHeading, 1) = dt_s;
  const double sw = gyro ? options_.gyro_sd_radps : options_.yaw_rate_sd_radps;
  const Eigen::Vector2d q(options_.accel_sd_mps2 * options_.accel_sd_mps2, sw * sw);
  p += g * q.asDiagonal() * g.transpose();
  const double qb =
      options_.clock_offset_noise_m_per_sqrt_s * options_.clock_offset_noise_m_per_sqrt_s;
  const double qd =
      options_.clock_drift_noise_mps_per_sqrt_s * options_.clock_drift_noise_mps_per_sqrt_s;
  p(kUkfB, kUkfB) += qb * dt_s + qd * dt_s * dt_s * dt_s / 3.0;
  p(kUkfB, kUkfBDot) += qd * dt_s * dt_s / 2.0;
  p(kUkfBDot, kUkfB) += qd * dt_s * dt_s / 2.0;
  p(kUkfBDot, kUkfBDot) += qd * dt_s;
  x_ = mean;
  p_ = 0.5 * (p + p.transpose());
}

bool BaderUkf::updateOdometry(const Odometry& odometry) {
  if (!initialized_ || !odometry.speed_mps.has_value() || !std::isfinite(*odometry.speed_mps))
    return false;
  const double sd = odometry.speed_sd_mps.value_or(options_.odometer_speed_sd_mps);
  if (!positiveFinite(sd)) return false;
  // z = v + n: linear, the Kalman update is exact.
  const double s = p_(kUkfV, kUkfV) + sd * sd;
  const UkfState k = p_.col(kUkfV) / s;
  x_ += k * (*odometry.speed_mps - x_(kUkfV));
  p_ -= k * k.transpose() * s;
  p_ = 0.5 * (p_ + p_.transpose());
  return true;
}

UkfUpdateReport BaderUkf::updatePaths(const std::vector<LocalizationPath>& paths) {
  UkfUpdateReport report;
  report.roles.assign(paths.size(), UkfPathRole::kNotSelected);
  if (!initialized_) return report;

  // Identification with the filter's own heading and clock estimates.
  const CompensationResult comp =
      compensateOrientation(paths, OrientationInput::estimated(x_(kUkfHeading)), geometry_);
  if (!comp.ok) return report;
  const PathSelection sel = selectPaths(comp.paths, x_(kUkfB), geometry_, options_.selection);
  std::array<int, radio::kNumEgoArrays> los{-1, -1, -1, -1};  // index into sel.selected
  for (size_t i = 0; i < sel.selected.size(); ++i) {
    const GlobalPath& g = sel.selected[i];
    const double angle = std::acos(std::clamp(-g.theta.dot(g.phi), -1.0, 1.0));
    if (angle > options_.los_angle_tolerance_rad) continue;
    int& best = los[static_cast<size_t>(g.array)];
    if (best < 0 || g.delay_rx_s < sel.selected[static_cast<size_t>(best)].delay_rx_s)
      best = static_cast<int>(i);
  }
  std::vector<size_t> single_bounce;
  for (size_t i = 0; i < sel.selected.size(); ++i) {
    if (los[static_cast<size_t>(sel.selected[i].array)] != static_cast<int>(i))
      single_bounce.push_back(i);
  }
  std::stable_sort(single_bounce.begin(), single_bounce.end(), [&](size_t a, size_t b) {
    return sel.selected[a].gain_abs > sel.selected[b].gain_abs;
  });

  const double gate_los = options_.gate_probability >= 1.0
                              ? std::numeric_limits<double>::infinity()
                              : chiSquareQuantile(options_.gate_probability, 5);
  const double gate_sb = options_.gate_probability >= 1.0
                             ? std::numeric_limits<double>::infinity()
                             : chiSquareQuantile(options_.gate_probability, 2);
  const Eigen::Vector3d r_b = geometry_.bs.position_world_m;
  const double bs_boresight = geometry_.bs.boresight_az_world_rad;

  auto mark = [&](int source, UtOutcome outcome, UkfPathRole role) {
    UkfPathRole& r = report.roles[static_cast<size_t>(source)];
    if (outcome == UtOutcome::kUpdated) {
      r = role;
      if (role == UkfPathRole::kLos)
        ++report.num_los;
      else
        ++report.num_single_bounce;
    } else if (outcome == UtOutcome::kGated) {
      r = UkfPathRole::kGated;
      ++report.num_gated;
    } else {
      r = UkfPathRole::kInvalidGeometry;
    }
  };

  // --- LOS updates: z = [c delay_rx, phi_az_local, phi_el, theta_az_local, theta_el] ---------
  const double sr = options_.range_sd_m, sd = options_.aod_sd_rad, sa = options_.aoa_sd_rad;
  Eigen::MatrixXd r_los = Eigen::MatrixXd::Zero(5, 5);
  r_los.diagonal() << sr * sr, sd * sd, sd * sd, sa * sa, sa * sa;
  const std::vector<bool> los_angles{false, true, false, true, false};
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    if (los[static_cast<size_t>(a)] < 0) continue;
    const GlobalPath& g = sel.selected[static_cast<size_t>(los[static_cast<size_t>(a)])];
    const LocalizationPath& m = paths[static_cast<size_t>(g.source_index)];
    Eigen::VectorXd z(5);
    z << g.pseudo_range_m, m.aod_bs_local.az_rad, m.aod_bs_local.el_rad, m.aoa_array_local.az_rad,
        m.aoa_array_local.el_rad;
    const double yaw = geometry_.ego.arrays[static_cast<size_t>(a)].boresight_yaw_vehicle_rad;
    auto h = [&](const UkfState& s, const Eigen::VectorXd&, Eigen::VectorXd* out) {
      const Eigen::Vector3d delta = arrayPosition(s, a, geometry_) - r_b;  // BS -> array
      const double range = delta.norm();
      if (!(range > 0.0)) return false;
      const radio::Direction dod = directionOf(delta);
      const radio::Direction doa = directionOf(-delta);
      (*out) << range - s(kUkfB), radio::wrapToPi(dod.az_rad - bs_boresight), dod.el_rad,
          radio::wrapToPi(doa.az_rad - s(kUkfHeading) - yaw), doa.el_rad;
      return true;
    };
    const UtOutcome outcome = unscentedUpdate(&x_, &p_, Eigen::MatrixXd(0, 0), h, z, r_los,
                                              los_angles, gate_los, options_);
    mark(g.source_index, outcome, UkfPathRole::kLos);
  }

  // --- Single-bounce updates: z = [theta_az_local, theta_el], DoD and delay augmented -----
  Eigen::MatrixXd r_sb = Eigen::MatrixXd::Zero(2, 2);
  r_sb.diagonal() << sa * sa, sa * sa;
  Eigen::MatrixXd n_sb = Eigen::MatrixXd::Zero(3, 3);
  n_sb.diagonal() << sd * sd, sd * sd, sr * sr;
  const std::vector<bool> sb_angles{true, false};
  for (size_t idx : single_bounce) {
    const GlobalPath& g = sel.selected[idx];
    if (!options_.use_single_bounce) {
      report.roles[static_cast<size_t>(g.source_index)] = UkfPathRole::kUnused;
      continue;
    }
    const double excess =
        g.pseudo_range_m + x_(kUkfB) - (arrayPosition(x_, g.array, geometry_) - r_b).norm();
    if (excess < options_.min_single_bounce_excess_m) {
      report.roles[static_cast<size_t>(g.source_index)] = UkfPathRole::kNearLos;
      continue;
    }
    const LocalizationPath& m = paths[static_cast<size_t>(g.source_index)];
    Eigen::VectorXd z(2);
    z << m.aoa_array_local.az_rad, m.aoa_array_local.el_rad;
    const int a = g.array;
    const double yaw = geometry_.ego.arrays[static_cast<size_t>(a)].boresight_yaw_vehicle_rad;
    auto h = [&](const UkfState& s, const Eigen::VectorXd& noise, Eigen::VectorXd* out) {
      // The DoD and path length with their noise removed: phi, R = c delay_rx + b.
      const radio::Direction dod_local{m.aod_bs_local.az_rad - noise(0),
                                       m.aod_bs_local.el_rad - noise(1)};
      const Eigen::Vector3d phi = unitVector(radio::globalFromBsLocal(geometry_.bs, dod_local));
      const double length = g.pseudo_range_m - noise(2) + s(kUkfB);
      const Eigen::Vector3d r_a = arrayPosition(s, a, geometry_);
      const Eigen::Vector3d delta = r_a - r_b;
      const double dist = delta.norm();
      const double denom = length - phi.dot(delta);
      if (!(length > dist + 1e-6) || !(denom > 1e-9)) return false;
      // |r_a - (r_B + d phi)| = R - d  =>  d = (R^2 - |Delta|^2) / (2 (R - phi . Delta))
      const double d_phi = (length * length - dist * dist) / (2.0 * denom);
      if (!(d_phi > 0.0 && d_phi < length)) return false;
      const Eigen::Vector3d scatterer = r_b + d_phi * phi;
      const radio::Direction doa = directionOf(scatterer - r_a);
      (*out) << radio::wrapToPi(doa.az_rad - s(kUkfHeading) - yaw), doa.el_rad;
      return true;
    };
    const UtOutcome outcome =
        unscentedUpdate(&x_, &p_, n_sb, h, z, r_sb, sb_angles, gate_sb, options_);
    mark(g.source_index, outcome, UkfPathRole::kSingleBounce);
  }
  return report;
}

}  // namespace canyon::tracker
