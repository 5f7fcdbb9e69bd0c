#include "tracker/filters/Ekf.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>

#include "channel/radio/Ura.h"
#include "tracker/common/OptionCheck.h"

namespace canyon::tracker {

const char* toString(EkfUpdateStatus status) {
  switch (status) {
    case EkfUpdateStatus::kAccepted:
      return "accepted";
    case EkfUpdateStatus::kGated:
      return "gated";
    case EkfUpdateStatus::kRecentred:
      return "recentred";
    case EkfUpdateStatus::kNotInitialised:
      return "not_initialised";
    case EkfUpdateStatus::kBadInput:
      return "bad_input";
  }
  return "unknown";
}

namespace {

bool fail(std::string* why, const char* field, double value, const char* range) {
  return detail::failOption(why, "EkfOptions", field, value, range);
}

using detail::positiveFinite;

}  // namespace

bool EkfOptions::IsValid(std::string* why) const {
  if (!positiveFinite(accel_sd_mps2))
    return fail(why, "accel_sd_mps2", accel_sd_mps2, "finite and > 0 (m/s^2)");
  if (!positiveFinite(yaw_rate_sd_radps))
    return fail(why, "yaw_rate_sd_radps", yaw_rate_sd_radps, "finite and > 0 (rad/s)");
  if (!positiveFinite(gyro_sd_radps))
    return fail(why, "gyro_sd_radps", gyro_sd_radps, "finite and > 0 (rad/s)");
  if (!positiveFinite(fix_sd_m)) return fail(why, "fix_sd_m", fix_sd_m, "finite and > 0 (m)");
  if (!positiveFinite(fix_row_sd_m))
    return fail(why, "fix_row_sd_m", fix_row_sd_m, "finite and > 0 (m)");
  if (!positiveFinite(heading_sd_rad))
    return fail(why, "heading_sd_rad", heading_sd_rad, "finite and > 0 (rad)");
  if (!(gate_probability > 0.0 && gate_probability <= 1.0))
    return fail(why, "gate_probability", gate_probability, "in (0, 1]");
  if (max_consecutive_rejections < 1)
    return fail(why, "max_consecutive_rejections", max_consecutive_rejections, ">= 1");
  return true;
}

PoseEkf::PoseEkf(EkfOptions options) : options_(options) {
  detail::requireValid(options_, "PoseEkf");
  // chi-square(2) quantile in closed form: -2 ln(1 - p).
  gate_ = options_.gate_probability >= 1.0 ? std::numeric_limits<double>::infinity()
                                           : -2.0 * std::log1p(-options_.gate_probability);
}

void PoseEkf::initialize(const Eigen::Vector2d& first_fix_m, const EkfPrior& prior) {
  x_ << first_fix_m.x(), first_fix_m.y(), prior.speed_mps, radio::wrapToPi(prior.heading_rad);
  p_.setZero();
  p_(0, 0) = p_(1, 1) = prior.position_sd_m * prior.position_sd_m;
  p_(2, 2) = prior.speed_sd_mps * prior.speed_sd_mps;
  p_(3, 3) = prior.heading_sd_rad * prior.heading_sd_rad;
  rejections_ = 0;
  initialized_ = true;
}

EkfState ekfMotion(const EkfState& s, double dt_s, double a, double w) {
  const double v = s(2), c = std::cos(s(3)), sn = std::sin(s(3)), h = 0.5 * dt_s * dt_s;
  EkfState out = s;
  out(0) += v * c * dt_s + h * (a * c - v * w * sn);
  out(1) += v * sn * dt_s + h * (a * sn + v * w * c);
  out(2) += a * dt_s;
  out(3) += w * dt_s;
  return out;
}

EkfCovariance ekfMotionJacobian(const EkfState& s, double dt_s) {
  const double v = s(2), c = std::cos(s(3)), sn = std::sin(s(3));
  EkfCovariance f = EkfCovariance::Identity();
  f(0, 2) = c * dt_s;
  f(0, 3) = -v * sn * dt_s;
  f(1, 2) = sn * dt_s;
  f(1, 3) = v * c * dt_s;
  return f;
}

Eigen::Matrix<double, 4, 2> ekfNoiseJacobian(const EkfState& s, double dt_s) {
  const double v = s(2), c = std::cos(s(3)), sn = std::sin(s(3)), h = 0.5 * dt_s * dt_s;
  Eigen::Matrix<double, 4, 2> g = Eigen::Matrix<double, 4, 2>::Zero();
  g(0, 0) = h * c;
  g(1, 0) = h * sn;
  g(2, 0) = dt_s;
  g(0, 1) = -v * h * sn;
  g(1, 1) = v * h * c;
  g(3, 1) = dt_s;
  return g;
}

void PoseEkf::predict(double dt_s, double yaw_rate_radps) {
  if (!initialized_ || !(dt_s > 0.0)) return;
  const bool gyro = std::isfinite(yaw_rate_radps);
  const EkfCovariance f = ekfMotionJacobian(x_, dt_s);
  const Eigen::Matrix<double, 4, 2> g = ekfNoiseJacobian(x_, dt_s);
  x_ = ekfMotion(x_, dt_s);
  if (gyro) x_(3) = radio::wrapToPi(x_(3) + yaw_rate_radps * dt_s);  // varpi' = varpi + w_g dt
  // P' = F P F^T + G diag(sigma_a^2, sigma_w^2) G^T
  const double sigma_w = gyro ? options_.gyro_sd_radps : options_.yaw_rate_sd_radps;
  const Eigen::Vector2d q(options_.accel_sd_mps2 * options_.accel_sd_mps2, sigma_w * sigma_w);
  p_ = f * p_ * f.transpose() + g * q.asDiagonal() * g.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
}

EkfUpdateStatus PoseEkf::update(const Eigen::Vector2d& fix_m, double* nis) {
  const double r = options_.fix_sd_m * options_.fix_sd_m;
  return update(fix_m, Eigen::Matrix2d(r * Eigen::Matrix2d::Identity()), nis);
}

EkfUpdateStatus PoseEkf::update(const Eigen::Vector2d& fix_m, const Eigen::Matrix2d& fix_covariance,
                                double* nis) {
  if (!initialized_) return EkfUpdateStatus::kNotInitialised;
  if (!fix_m.allFinite() || !fix_covariance.allFinite()) return EkfUpdateStatus::kBadInput;
  // z = H s + n, H = [I_2 0]
  const Eigen::Vector2d nu = fix_m - x_.head<2>();
  const Eigen::Matrix2d s = p_.topLeftCorner<2, 2>() + fix_covariance;
  const Eigen::LLT<Eigen::Matrix2d> llt(s);
  if (llt.info() != Eigen::Success) return EkfUpdateStatus::kBadInput;
  const double d2 = nu.dot(llt.solve(nu));
  if (nis != nullptr) *nis = d2;
  if (d2 > gate_) {
    if (++rejections_ <= options_.max_consecutive_rejections) return EkfUpdateStatus::kGated;
    // A run of rejections: the track is lost; re-centre on this fix, keep speed and heading.
    x_.head<2>() = fix_m;
    p_.row(0).setZero();
    p_.row(1).setZero();
    p_.col(0).setZero();
    p_.col(1).setZero();
    p_.topLeftCorner<2, 2>() = fix_covariance;
    rejections_ = 0;
    return EkfUpdateStatus::kRecentred;
  }
  rejections_ = 0;
  // K = P H^T S^-1
  const Eigen::Matrix<double, 4, 2> pht = p_.leftCols<2>();
  const Eigen::Matrix<double, 4, 2> k = llt.solve(pht.transpose()).transpose();
  x_ += k * nu;
  x_(3) = radio::wrapToPi(x_(3));
  // Joseph form: P = (I - K H) P (I - K H)^T + K R K^T
  EkfCovariance ikh = EkfCovariance::Identity();
  ikh.leftCols<2>() -= k;
  p_ = ikh * p_ * ikh.transpose() + k * fix_covariance * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
  return EkfUpdateStatus::kAccepted;
}

namespace {
/// Scalar update of state component `i` with z = s_i + n, n ~ N(0, r) (Joseph form).
void scalarUpdate(int i, double innovation, double r, EkfState* x, EkfCovariance* p) {
  const double s = (*p)(i, i) + r;
  const Eigen::Matrix<double, 4, 1> k = p->col(i) / s;
  *x += k * innovation;
  EkfCovariance ikh = EkfCovariance::Identity();
  ikh.col(i) -= k;
  *p = ikh * *p * ikh.transpose() + r * k * k.transpose();
  *p = 0.5 * (*p + p->transpose());
}
}  // namespace

EkfUpdateStatus PoseEkf::updateHeading(double heading_rad, double sd_rad) {
  if (!initialized_) return EkfUpdateStatus::kNotInitialised;
  if (!std::isfinite(heading_rad) || !positiveFinite(sd_rad)) return EkfUpdateStatus::kBadInput;
  scalarUpdate(3, radio::wrapToPi(heading_rad - x_(3)), sd_rad * sd_rad, &x_, &p_);
  x_(3) = radio::wrapToPi(x_(3));
  return EkfUpdateStatus::kAccepted;
}

EkfUpdateStatus PoseEkf::updateSpeed(double speed_mps, double sd_mps) {
  if (!initialized_) return EkfUpdateStatus::kNotInitialised;
  if (!std::isfinite(speed_mps) || !positiveFinite(sd_mps)) return EkfUpdateStatus::kBadInput;
  scalarUpdate(2, speed_mps - x_(2), sd_mps * sd_mps, &x_, &p_);
  return EkfUpdateStatus::kAccepted;
}

}  // namespace canyon::tracker
