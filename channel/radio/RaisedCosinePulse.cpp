#include "channel/radio/RaisedCosinePulse.h"

#include <cmath>

#include "channel/radio/Constants.h"

namespace canyon::radio {
namespace {

double sinc(double x) {
  if (std::abs(x) < 1e-9) return 1.0 - (kPi * x) * (kPi * x) / 6.0;
  return std::sin(kPi * x) / (kPi * x);
}

/// d sinc / dx = (cos(pi x) - sinc(x)) / x, -pi^2 x / 3 near 0.
double sincDerivative(double x) {
  if (std::abs(x) < 1e-5) return -kPi * kPi * x / 3.0;
  return (std::cos(kPi * x) - sinc(x)) / x;
}

/// d f_p / dx in units of x = t / T_s, away from the singularity: the quotient rule on
/// sinc(x) cos(pi beta x) / (1 - (2 beta x)^2).
double normalisedDerivative(double x, double beta) {
  const double denominator = 1.0 - 4.0 * beta * beta * x * x;
  const double c = std::cos(kPi * beta * x);
  const double numerator = sinc(x) * c;
  const double numerator_dx =
      sincDerivative(x) * c - sinc(x) * kPi * beta * std::sin(kPi * beta * x);
  return numerator_dx / denominator +
         numerator * 8.0 * beta * beta * x / (denominator * denominator);
}

}  // namespace

RaisedCosinePulse::RaisedCosinePulse(double sample_period_s, double rolloff)
    : sample_period_s_(sample_period_s), rolloff_(rolloff) {}

double RaisedCosinePulse::value(double t_s) const {
  const double x = t_s / sample_period_s_;
  const double bx2 = 2.0 * rolloff_ * x;
  const double denominator = 1.0 - bx2 * bx2;
  if (std::abs(denominator) < 1e-8) {
    // Removable singularity at |t| = T_s / (2 beta): the limit is (pi / 4) sinc(1 / (2 beta)).
    return kPi / 4.0 * sinc(1.0 / (2.0 * rolloff_));
  }
  return sinc(x) * std::cos(kPi * rolloff_ * x) / denominator;
}

double RaisedCosinePulse::derivative(double t_s) const {
  const double x = t_s / sample_period_s_;
  if (rolloff_ > 0.0) {
    const double singular = 1.0 / (2.0 * rolloff_);
    constexpr double kHalfWidth = 1e-4;
    const double offset = std::abs(x) - singular;
    if (std::abs(offset) < kHalfWidth) {
      // The quotient rule cancels badly here; the derivative itself is smooth.
      const double sign = x < 0.0 ? -1.0 : 1.0;
      const double lo = normalisedDerivative(sign * (singular - kHalfWidth), rolloff_);
      const double hi = normalisedDerivative(sign * (singular + kHalfWidth), rolloff_);
      const double w = (offset + kHalfWidth) / (2.0 * kHalfWidth);
      return ((1.0 - w) * lo + w * hi) / sample_period_s_;
    }
  }
  return normalisedDerivative(x, rolloff_) / sample_period_s_;
}

void RaisedCosinePulse::taps(double delay_s, Eigen::Ref<Eigen::VectorXd> out) const {
  for (Eigen::Index d = 0; d < out.size(); ++d) {
    out[d] = value(static_cast<double>(d) * sample_period_s_ - delay_s);
  }
}

Eigen::VectorXd RaisedCosinePulse::taps(double delay_s, int num_taps) const {
  Eigen::VectorXd out(num_taps);
  taps(delay_s, out);
  return out;
}

}  // namespace canyon::radio
