#pragma once

#include <Eigen/Core>

// The filtering function f_p of eq. (chan_mod): a raised-cosine pulse of symbol period T_s and
// roll-off beta,
//   f_p(t) = sinc(t / T_s) cos(pi beta t / T_s) / (1 - (2 beta t / T_s)^2),
//   sinc(x) = sin(pi x) / (pi x),  f_p(+-T_s / (2 beta)) = (pi / 4) sinc(1 / (2 beta)).
// Normalisation: unit peak, f_p(0) = 1, and f_p(k T_s) = 0 for k != 0 (Nyquist), so a path
// whose delay falls on a sample puts its whole complex gain into that one tap. Over all
// integers sum_k f_p(k T_s - t) = 1 for every t (the taps of a path add up to its gain), and
// sum_k f_p(k T_s - t)^2 averages 1 - beta / 4 over t.
namespace canyon::radio {

class RaisedCosinePulse {
 public:
  RaisedCosinePulse(double sample_period_s, double rolloff);

  /// f_p(t).
  double value(double t_s) const;
  /// d f_p / dt, 1/s (analytic; across the removable singularity |t| = T_s / (2 beta) the
  /// derivative is interpolated linearly over +-1e-4 T_s, where it is smooth).
  double derivative(double t_s) const;

  /// p(tau) of the paper: out[d] = f_p(d T_s - tau), d = 0..out.size()-1, for a delay tau
  /// measured from the start of the receiver's window.
  void taps(double delay_s, Eigen::Ref<Eigen::VectorXd> out) const;
  Eigen::VectorXd taps(double delay_s, int num_taps) const;

  double samplePeriod_s() const { return sample_period_s_; }
  double rolloff() const { return rolloff_; }

 private:
  double sample_period_s_;
  double rolloff_;
};

}  // namespace canyon::radio
