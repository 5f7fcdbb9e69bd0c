#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "channel/bounds/MisspecifiedBound.h"
#include "tests/channel/bounds/MisspecifiedFixture.h"

namespace canyon::bounds {
namespace {

using namespace canyon::bounds::testing;

// The MCRB is attained: a mismatched ML estimator (the one-path model fitted by the same
// variable-projection LM to noisy measurements, started at theta0) has its covariance about
// theta0 at the MCRB and its MSE about the truth at the LB. The transmit power is 70 dB below
// the default: the step's energy SNR is then 157 (22 dB) and the LB is 5.4 times the MCRB (at
// -40 dB it is 442 times and the check of the LB would be a check of the bias alone; at -70 dB,
// 12 dB of energy SNR, the estimator leaves the asymptotic region: variance / MCRB 1.9, as
// for the matched model's variance / CRB, 2.2).
TEST(MisspecifiedBound, MonteCarloOfTheMismatchedMlAttainsMcrbAndLb) {
  const double rho = 0.3, power_db = -60.0;
  const channel::Path strong = path(2e-6, 0.3, 103.3e-9, 0.35, 0.08, 0.4, -0.12);
  channel::Path weak = strong;
  weak.gain = strong.gain * std::polar(rho, 0.7);
  weak.delay_s += 0.25e-9;
  weak.aoa_az_rad += 0.03;
  const radio::RadioOptions radio = quietRadio();
  radio::MeasurementSynthesizer synth(radio);
  const std::vector<channel::Path> paths{strong, weak};
  radio::Measurements m = synthesize(synth, paths, beamsAt(paths, synth.bs(), synth.layout(), 8));
  m.sqrt_tx_power *= std::pow(10.0, power_db / 20.0);
  const std::vector<LocalPath> truth = local(paths, synth);
  MisspecifiedBoundOptions o;
  o.num_paths = 1;
  const MisspecifiedBoundCalculator calc(radio, o);
  const ArrayMisspecifiedBound b = calc.compute(truth, {}, m.arrays[0], m);
  ASSERT_TRUE(b.valid);
  ASSERT_EQ(b.truth_index[0], 0);
  const Eigen::MatrixXcd mu_bar = calc.mean(truth, m.arrays[0], m);
  const LocalPath& p0 = b.pseudo_true[0];
  std::mt19937 rng(11);
  std::normal_distribution<double> n01;
  const double sd = std::sqrt(m.noise_variance_w / 2.0);
  const int trials = 400;
  std::vector<double> dt, daz;
  for (int t = 0; t < trials; ++t) {
    Eigen::MatrixXcd y = mu_bar;
    for (Eigen::Index i = 0; i < y.size(); ++i)
      y.data()[i] += std::complex<double>(sd * n01(rng), sd * n01(rng));
    const PseudoTrueFit fit = calc.solver().fit(y, b.pseudo_true, m.arrays[0], m);
    dt.push_back(fit.paths[0].delay_in_window_s - p0.delay_in_window_s);
    daz.push_back(fit.paths[0].aoa_local.az_rad - p0.aoa_local.az_rad);
  }
  const auto moments = [&](const std::vector<double>& v, double bias, double* var, double* mse) {
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    *var = 0.0;
    *mse = 0.0;
    for (double x : v) {
      *var += (x - mean) * (x - mean);
      *mse += (x + bias) * (x + bias);  // error about the truth: (theta - theta0) + bias
    }
    *var /= static_cast<double>(v.size() - 1);
    *mse /= static_cast<double>(v.size());
  };
  double var_t, mse_t, var_az, mse_az;
  moments(dt, b.bias[0][kDelay], &var_t, &mse_t);
  moments(daz, b.bias[0][kAoaAz], &var_az, &mse_az);
  const double mcrb_t = std::pow(b.mcrb_sd[0].delay_s, 2), lb_t = std::pow(b.lb_sd[0].delay_s, 2);
  const double mcrb_az = std::pow(b.mcrb_sd[0].aoa_az_rad, 2),
               lb_az = std::pow(b.lb_sd[0].aoa_az_rad, 2);
  std::printf(
      "delay: var/MCRB %.3f, MSE/LB %.3f, LB/MCRB %.2f; aoa az: var/MCRB %.3f, MSE/LB %.3f, "
      "LB/MCRB %.2f\n",
      var_t / mcrb_t, mse_t / lb_t, lb_t / mcrb_t, var_az / mcrb_az, mse_az / lb_az,
      lb_az / mcrb_az);
  // The bias matters here (else MSE = variance and the second check would repeat the first).
  EXPECT_GT(lb_t / mcrb_t, 3.0);
  // 400 draws: a sample variance has a relative sd of sqrt(2 / 399) = 7 %; 20 % is 2.8 sd.
  EXPECT_NEAR(var_t / mcrb_t, 1.0, 0.2);
  EXPECT_NEAR(mse_t / lb_t, 1.0, 0.2);
  EXPECT_NEAR(var_az / mcrb_az, 1.0, 0.2);
  EXPECT_NEAR(mse_az / lb_az, 1.0, 0.2);
}

}  // namespace
}  // namespace canyon::bounds
