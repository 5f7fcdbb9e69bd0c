// The motion statistics against closed forms: a sinusoidal heading, white heading jitter, a
// random walk, and the validation of the input.
#include "cosim/calibration/MotionStatistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

namespace canyon::cosim {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

MotionTrace sinusoid(double amplitude_deg, double frequency_hz, int steps, double dt_s) {
  MotionTrace t;
  t.dt_s = dt_s;
  for (int k = 0; k < steps; ++k) {
    const double phase = 2.0 * std::numbers::pi * frequency_hz * k * dt_s;
    t.heading_rad.push_back(0.3 + amplitude_deg / kDeg * std::sin(phase));  // 0.3 rad: road
    t.lateral_m.push_back(-1.75 + 0.2 * std::sin(phase));
  }
  return t;
}

TEST(MotionStatistics, SinusoidalHeadingMatchesTheClosedForms) {
  // 1.5625 Hz = bin 2 of a 128-step segment at 10 ms; 256 steps = 4 whole periods of 0.64 s
  // (3 Welch segments of 2 periods each).
  const double a = 1.2, f = 1.5625, dt = 0.01;
  const MotionStatistics s = motionStatistics({sinusoid(a, f, 256, dt)});
  EXPECT_EQ(s.trajectories, 1);
  EXPECT_EQ(s.steps, 256);
  // |A sin| over whole periods: median A sin(pi/4), p95 A sin(0.95 pi/2), sd A / sqrt(2).
  EXPECT_NEAR(s.heading_deviation_p50_deg, a * std::sin(std::numbers::pi / 4), 0.01);
  EXPECT_NEAR(s.heading_deviation_p95_deg, a * std::sin(0.95 * std::numbers::pi / 2), 0.01);
  EXPECT_NEAR(s.heading_sd_deg, a / std::sqrt(2.0), 1e-3);
  // The increments are a sinusoid too: lag-1 autocorrelation cos(2 pi f dt).
  EXPECT_NEAR(s.heading_change_acf1, std::cos(2.0 * std::numbers::pi * f * dt), 0.01);
  // Per-step change: |d/dt| median = A 2 pi f dt sin(pi/4) (small steps); the samples' phases
  // are 5.6 deg (0.098 rad) apart, so the discrete median is within one phase step (10 %) of it.
  EXPECT_NEAR(s.heading_change_p50_deg,
              a * 2.0 * std::numbers::pi * f * dt * std::sin(std::numbers::pi / 4), 0.1 * 0.0833);
  // The mean square A^2/2 (Parseval) spreads over the tone's bin and its two neighbours (Hann:
  // 2/3 and 1/6 + 1/6); bins 1-2 are in the low band, bin 3 (2.34 Hz) in the mid band.
  EXPECT_NEAR(s.band_low_deg2 + s.band_mid_deg2, a * a / 2.0, 0.03 * a * a);
  EXPECT_GT(s.band_low_deg2, 0.7 * a * a / 2.0);
  EXPECT_LT(s.band_high_deg2, 1e-6);
  // Lateral: 0.2 sin about its mean.
  EXPECT_NEAR(s.lateral_deviation_p95_m, 0.2 * std::sin(0.95 * std::numbers::pi / 2), 0.002);
}

TEST(MotionStatistics, WhiteJitterIsFlatAndAntiCorrelatedStepToStep) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 0.5 / kDeg);  // 0.5 deg per step, independent
  std::vector<MotionTrace> traces;
  for (int t = 0; t < 40; ++t) {
    MotionTrace m;
    for (int k = 0; k < 256; ++k) {
      m.heading_rad.push_back(n(rng));
      m.lateral_m.push_back(0.0);
    }
    traces.push_back(m);
  }
  const MotionStatistics s = motionStatistics(traces);
  EXPECT_NEAR(s.heading_sd_deg, 0.5, 0.02);
  // |N(0, 2 sigma^2)| median = 0.6745 sqrt(2) sigma.
  EXPECT_NEAR(s.heading_change_p50_deg, 0.6745 * std::sqrt(2.0) * 0.5, 0.02);
  EXPECT_NEAR(s.heading_change_acf1, -0.5, 0.03);
  // Flat spectrum, sigma^2 / (f_s / 2) per Hz: band powers in proportion to their bins
  // (df = 0.78125 Hz; mid: bins 3..12; high: bins 13..63 and half the Nyquist bin).
  const double per_hz = 0.25 / 50.0, df = 100.0 / kSpectrumSegment;
  EXPECT_NEAR(s.band_mid_deg2, per_hz * 10 * df, 0.15 * per_hz * 10 * df);
  EXPECT_NEAR(s.band_high_deg2, per_hz * 51.5 * df, 0.08 * per_hz * 51.5 * df);
  EXPECT_DOUBLE_EQ(s.lateral_deviation_p95_m, 0.0);
}

TEST(MotionStatistics, RandomWalkHasUncorrelatedSteps) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 0.1 / kDeg);
  MotionTrace m;
  double h = 0.0;
  for (int k = 0; k < 20000; ++k) {
    h += n(rng);
    m.heading_rad.push_back(h);
    m.lateral_m.push_back(0.0);
  }
  EXPECT_NEAR(motionStatistics({m}).heading_change_acf1, 0.0, 0.03);
}

TEST(MotionStatistics, RejectsEmptyAndMixedInput) {
  EXPECT_THROW(motionStatistics({}), std::invalid_argument);
  MotionTrace a = sinusoid(1.0, 1.0, 50, 0.01), b = sinusoid(1.0, 1.0, 50, 0.02);
  b.name = "other";
  try {
    motionStatistics({a, b});
    FAIL() << "mixed steps accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("other"), std::string::npos) << e.what();
  }
  a.lateral_m.pop_back();
  EXPECT_THROW(motionStatistics({a}), std::invalid_argument);
}

}  // namespace
}  // namespace canyon::cosim
