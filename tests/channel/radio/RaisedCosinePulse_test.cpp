#include "channel/radio/RaisedCosinePulse.h"

#include <cmath>

#include <vector>

#include <gtest/gtest.h>

#include "channel/radio/Constants.h"

namespace canyon::radio {
namespace {

constexpr double kTs = 1e-9;

TEST(RaisedCosinePulseTest, UnitPeakAndNyquistZeros) {
  const RaisedCosinePulse pulse(kTs, 0.4);
  EXPECT_NEAR(pulse.value(0.0), 1.0, 1e-15);
  for (int k = 1; k < 40; ++k) {
    EXPECT_NEAR(pulse.value(k * kTs), 0.0, 1e-15);
    EXPECT_NEAR(pulse.value(-k * kTs), 0.0, 1e-15);
  }
  EXPECT_NEAR(pulse.value(0.3e-9), pulse.value(-0.3e-9), 1e-15);  // even
}

TEST(RaisedCosinePulseTest, ContinuousAtTheRemovableSingularity) {
  const RaisedCosinePulse pulse(kTs, 0.4);
  const double t_sing = kTs / (2.0 * 0.4);
  const double limit = kPi / 4.0 * std::sin(kPi / 0.8) / (kPi / 0.8);
  EXPECT_NEAR(pulse.value(t_sing), limit, 1e-12);
  EXPECT_NEAR(pulse.value(t_sing * (1.0 + 1e-6)), limit, 1e-6);
  EXPECT_NEAR(pulse.value(t_sing * (1.0 - 1e-6)), limit, 1e-6);
}

TEST(RaisedCosinePulseTest, TapsPeakAtThePathDelay) {
  const RaisedCosinePulse pulse(kTs, 0.4);
  for (double delay : {0.0, 3.0e-9, 7.25e-9, 12.5e-9, 20.9e-9}) {
    const Eigen::VectorXd p = pulse.taps(delay, 32);
    Eigen::Index best = 0;
    p.maxCoeff(&best);
    EXPECT_EQ(best, static_cast<Eigen::Index>(std::lround(delay / kTs - 1e-9))) << delay;
    // The underlying continuous pulse f_p(t - delay) peaks exactly at t = delay.
    EXPECT_GT(pulse.value(0.0), pulse.value(0.01e-9));
  }
  // On a sample: one tap carries the whole gain.
  const Eigen::VectorXd on_sample = pulse.taps(5e-9, 32);
  EXPECT_NEAR(on_sample[5], 1.0, 1e-15);
  EXPECT_NEAR(on_sample.sum(), 1.0, 1e-14);
}

TEST(RaisedCosinePulseTest, NormalisationOfTheTaps) {
  const RaisedCosinePulse pulse(kTs, 0.4);
  // Sum over many taps is 1 for any delay; the energy averages 1 - beta / 4 over the delay.
  double mean_energy = 0.0;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    const double delay = 100e-9 + kTs * (i + 0.5) / n;
    const Eigen::VectorXd p = pulse.taps(delay, 400);
    EXPECT_NEAR(p.sum(), 1.0, 1e-5);
    mean_energy += p.squaredNorm() / n;
  }
  EXPECT_NEAR(mean_energy, 1.0 - 0.4 / 4.0, 1e-4);
}

// The analytic derivative against central differences of f_p, also across the removable
// singularity |t| = T_s / (2 beta) and at t = 0 (where it vanishes).
TEST(RaisedCosinePulseTest, DerivativeMatchesCentralDifferences) {
  for (double beta : {0.0, 0.25, 0.4, 1.0}) {
    const RaisedCosinePulse pulse(kTs, beta);
    std::vector<double> ts_units = {0.0, 0.3, -0.77, 1.0, 2.5, -6.3, 17.1};
    if (beta > 0.0)
      for (double o : {0.0, 3e-5, -2e-4, 1e-3}) {
        ts_units.push_back(1.0 / (2.0 * beta) + o);
        ts_units.push_back(-1.0 / (2.0 * beta) - o);
      }
    for (double x : ts_units) {
      const double t = x * kTs, h = 1e-4 * kTs;
      const double numerical = (pulse.value(t + h) - pulse.value(t - h)) / (2.0 * h);
      EXPECT_NEAR(pulse.derivative(t) * kTs, numerical * kTs, 1e-6)
          << "beta " << beta << " t = " << x << " T_s";
    }
  }
}

}  // namespace
}  // namespace canyon::radio
