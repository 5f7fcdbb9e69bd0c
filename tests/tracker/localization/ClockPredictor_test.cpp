#include "tracker/localization/ClockPredictor.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace canyon::tracker {
namespace {

// Noise-free fixes of a linear clock: the filter converges to its offset and drift.
TEST(ClockPredictor, ConvergesToALinearClock) {
  ClockPredictor p;
  const double c0 = 3.0, drift = -7.0;  // m, m/s
  p.initialise(0.0, c0);
  for (int k = 1; k <= 300; ++k) p.update(0.01 * k, c0 + drift * 0.01 * k);
  EXPECT_NEAR(p.drift_mps(), drift, 0.05);
  EXPECT_NEAR(p.predict_m(3.5), c0 + drift * 3.5, 0.05);
}

// The first update after initialisation: the closed form of the 2-state Kalman gain.
TEST(ClockPredictor, FirstUpdateMatchesTheClosedForm) {
  ClockPredictorOptions o;
  o.drift_walk_mps_per_sqrt_s = 0.0;  // Q = 0: P_1|0 = F P_0 F^T
  ClockPredictor p(o);
  p.initialise(0.0, 0.0);
  const double dt = 0.01, z = 0.2;
  const double r = o.fix_sd_m * o.fix_sd_m, vd = o.max_drift_mps * o.max_drift_mps / 3.0;
  // P_1|0 = [r + dt^2 vd, dt vd; dt vd, vd]; K = P_1|0 e_1 / (P_00 + r).
  const double p00 = r + dt * dt * vd, p10 = dt * vd;
  const double k0 = p00 / (p00 + r), k1 = p10 / (p00 + r);
  p.update(dt, z);
  EXPECT_NEAR(p.predict_m(dt), k0 * z, 1e-12);
  EXPECT_NEAR(p.drift_mps(), k1 * z, 1e-12);
}

// The drift cannot leave the oscillator's bound, however wrong a fix is.
TEST(ClockPredictor, DriftStaysWithinThePhysicalBound) {
  ClockPredictor p;
  p.initialise(0.0, 0.0);
  p.update(0.01, 50.0);
  EXPECT_LE(std::abs(p.drift_mps()), ClockPredictorOptions{}.max_drift_mps);
  EXPECT_GT(p.predictionSd_m(1.0), p.predictionSd_m(0.01));
}

TEST(ClockPredictor, InvalidOptionsNameTheField) {
  ClockPredictorOptions o;
  o.fix_sd_m = 0.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("fix_sd_m"), std::string::npos) << why;
  EXPECT_THROW(ClockPredictor{o}, std::invalid_argument);
  o = {};
  o.max_drift_mps = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_drift_mps"), std::string::npos) << why;
}

}  // namespace
}  // namespace canyon::tracker
