#include "tracker/localization/ClockPredictor.h"

#include <algorithm>
#include <cmath>

#include "tracker/common/OptionCheck.h"

namespace canyon::tracker {

bool ClockPredictorOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(fix_sd_m) && fix_sd_m > 0.0))
    return detail::failOption(why, "ClockPredictorOptions", "fix_sd_m", fix_sd_m,
                              "finite and > 0 (m)");
  if (!(std::isfinite(drift_walk_mps_per_sqrt_s) && drift_walk_mps_per_sqrt_s >= 0.0))
    return detail::failOption(why, "ClockPredictorOptions", "drift_walk_mps_per_sqrt_s",
                              drift_walk_mps_per_sqrt_s, "finite and >= 0 (m/s/sqrt(s))");
  if (!(std::isfinite(max_drift_mps) && max_drift_mps > 0.0))
    return detail::failOption(why, "ClockPredictorOptions", "max_drift_mps", max_drift_mps,
                              "finite and > 0 (m/s)");
  return true;
}

ClockPredictor::ClockPredictor(ClockPredictorOptions options) : options_(options) {
  detail::requireValid(options_, "ClockPredictor");
}

void ClockPredictor::initialise(double time_s, double c_t_off_m) {
  initialised_ = true;
  time_s_ = time_s;
  x_ << c_t_off_m, 0.0;
  p_.setZero();
  p_(0, 0) = options_.fix_sd_m * options_.fix_sd_m;
  p_(1, 1) = options_.max_drift_mps * options_.max_drift_mps / 3.0;  // uniform in the bound
}

void ClockPredictor::propagate(double dt_s, Eigen::Vector2d* x, Eigen::Matrix2d* p) const {
  if (!(dt_s > 0.0)) return;
  Eigen::Matrix2d f;
  f << 1.0, dt_s, 0.0, 1.0;
  const double q = options_.drift_walk_mps_per_sqrt_s * options_.drift_walk_mps_per_sqrt_s;
  Eigen::Matrix2d qm;
  qm << dt_s * dt_s * dt_s / 3.0, dt_s * dt_s / 2.0, dt_s * dt_s / 2.0, dt_s;
  *x = f * *x;
  *p = f * *p * f.transpose() + q * qm;
}

double ClockPredictor::predict_m(double time_s) const {
  return x_(0) + x_(1) * std::max(0.0, time_s - time_s_);
}

double ClockPredictor::predictionSd_m(double time_s) const {
  Eigen::Vector2d x = x_;
  Eigen::Matrix2d p = p_;
  propagate(time_s - time_s_, &x, &p);
  return std::sqrt(p(0, 0));
}

void ClockPredictor::update(double time_s, double c_t_off_m) {
  propagate(time_s - time_s_, &x_, &p_);
  time_s_ = std::max(time_s, time_s_);
  // z = H x + v, H = [1 0], R = fix_sd^2.
  const double s = p_(0, 0) + options_.fix_sd_m * options_.fix_sd_m;
  const Eigen::Vector2d k = p_.col(0) / s;
  const double innovation = c_t_off_m - x_(0);
  x_ += k * innovation;
  p_ -= k * p_.row(0);
  p_ = 0.5 * (p_ + p_.transpose());
  x_(1) = std::clamp(x_(1), -options_.max_drift_mps, options_.max_drift_mps);
}

}  // namespace canyon::tracker
