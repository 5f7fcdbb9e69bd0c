// The acquisition detector: its threshold against the Gamma law of the noise energy (analytic for
// K = 1, the false-alarm rate by simulation), the first crossing, misses and the window start.
#include "channel/radio/AcquisitionDetector.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace canyon::radio {
namespace {

// K = 1: E / sigma^2 is exponential, so gamma = -sigma^2 ln p with p the per-lag probability.
TEST(AcquisitionDetector, ThresholdIsTheExponentialQuantileForOneEntry) {
  const double p_fa = 1e-3, sigma2 = 2.5;
  const int lags = 100;
  const double per_lag = 1.0 - std::pow(1.0 - p_fa, 1.0 / lags);
  EXPECT_NEAR(acquisitionThreshold(1, sigma2, lags, p_fa), -sigma2 * std::log(per_lag), 1e-9);
}

// The false-alarm probability over a signal-free window, by simulation: Gamma(K) energies.
TEST(AcquisitionDetector, FalseAlarmRateIsTheStatedOne) {
  const int k = 16, lags = 64, trials = 20000;
  const double p_fa = 0.1, sigma2 = 1e-12;
  std::mt19937_64 rng(3);
  std::gamma_distribution<double> noise(k, 1.0);
  AcquisitionSearch search;
  search.entries_per_lag = k;
  search.noise_variance = sigma2;
  search.sample_period_s = 1e-9;
  search.energy.resize(lags);
  int alarms = 0;
  for (int t = 0; t < trials; ++t) {
    for (double& e : search.energy) e = sigma2 * noise(rng);
    alarms += detectFirstArrival(search, p_fa, lags) >= 0 ? 1 : 0;
  }
  const double rate = static_cast<double>(alarms) / trials;
  EXPECT_NEAR(rate, p_fa, 4.0 * std::sqrt(p_fa * (1 - p_fa) / trials)) << rate;
}

TEST(AcquisitionDetector, FirstCrossingMissAndWindowStart) {
  AcquisitionSearch search;
  search.start_rx_s = 10e-9;
  search.sample_period_s = 1e-9;
  search.entries_per_lag = 4;
  search.noise_variance = 1.0;
  search.energy.assign(50, 4.0);  // the noise mean
  EXPECT_EQ(detectFirstArrival(search, 1e-3, 28), -1);
  const double gamma = acquisitionThreshold(4, 1.0, 50, 1e-3);
  search.energy[30] = 2 * gamma;
  search.energy[20] = 1.01 * gamma;
  EXPECT_EQ(detectFirstArrival(search, 1e-3, 28), 20);  // the earliest within 28 before the peak
  EXPECT_EQ(detectFirstArrival(search, 1e-3, 5), 30);   // lag 20 is beyond the search-back
  search.energy[1] = 1.5 * gamma;                       // 29 lags before the peak: beyond 28
  EXPECT_EQ(detectFirstArrival(search, 1e-3, 28), 20);
  // A peak 1000 x the threshold: lag 20 (30 dB below it) is under the 25 dB floor; lag 25,
  // 20 dB below, is the first arrival.
  search.energy[30] = 1000 * gamma;
  search.energy[25] = 10 * gamma;
  EXPECT_EQ(detectFirstArrival(search, 1e-3, 28), 25);
  EXPECT_EQ(detectFirstArrival(search, 1e-3, 28, 40.0), 20);
  // Lag 20 is at 30 ns on the receiver's clock; 2.5 ns before it, rounded down: 27 ns.
  EXPECT_NEAR(windowStartFromDetection(search, 20, 2.5e-9), 27e-9, 1e-18);
  EXPECT_NEAR(windowStartFromDetection(search, 20, 2e-9), 28e-9, 1e-18);
  EXPECT_THROW(acquisitionThreshold(0, 1.0, 50, 1e-3), std::invalid_argument);
  EXPECT_THROW(acquisitionThreshold(4, 1.0, 50, 1.0), std::invalid_argument);
  EXPECT_THROW(acquisitionThreshold(4, 0.0, 50, 1e-3), std::invalid_argument);
}

// The default search (K = 160 x 4 x 4, 1024 lags, 1e-3): the figure docs/radio.md quotes.
TEST(AcquisitionDetector, DefaultThresholdAboveTheNoiseMean) {
  const int k = 160 * 16;
  const double ratio = acquisitionThreshold(k, 1.0, 1024, 1e-3) / k;
  EXPECT_NEAR(ratio, 1.094, 0.01) << ratio;
}

}  // namespace
}  // namespace canyon::radio
