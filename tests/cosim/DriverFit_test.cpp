// The driver fit recovers the free parameters of a driver from its own motion (other seeds), and
// the simulation's options are checked.
#include "cosim/calibration/DriverFit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace canyon::cosim {
namespace {

TEST(DriverFit, RecoversTheParametersOfAKnownDriver) {
  driver::LookaheadDriverOptions truth;
  truth.control_noise_sd = 0.25;
  truth.control_noise_corr_time_s = 0.0;
  truth.neuromuscular_lag_s = 0.05;
  DriverSimulationOptions target_sim;
  target_sim.seeds = 48;
  target_sim.first_seed = 1001;  // not the fit's seeds
  const MotionStatistics target = motionStatistics(simulateDriver(truth, target_sim));

  DriverSimulationOptions fit_sim;
  fit_sim.seeds = 24;
  const DriverFitResult r = fitDriver(target, driver::LookaheadDriverOptions{}, fit_sim);
  EXPECT_NEAR(r.fitted.control_noise_sd, 0.25, 0.05);
  EXPECT_LT(r.fitted.control_noise_corr_time_s, 0.03);
  EXPECT_NEAR(r.fitted.neuromuscular_lag_s, 0.05, 0.03);
  // Untouched: the paper's constants and the steering-rate spread.
  EXPECT_EQ(r.fitted.gain_Ke, 2.0);
  EXPECT_EQ(r.fitted.steer_rate_sd_radps, 0.17);
  EXPECT_LT(r.mismatch, 0.1);
  ASSERT_EQ(r.parameters.size(), 3u);
  EXPECT_EQ(r.parameters[0].key, "driver.control_noise_sd");
}

TEST(DriverFit, SmoothAndJitteryDriversAreFarApart) {
  driver::LookaheadDriverOptions jittery;
  jittery.control_noise_sd = 0.5;
  jittery.control_noise_corr_time_s = 0.0;
  jittery.neuromuscular_lag_s = 0.01;
  DriverSimulationOptions o;
  o.seeds = 16;
  const MotionStatistics smooth = motionStatistics(simulateDriver({}, o));
  const MotionStatistics rough = motionStatistics(simulateDriver(jittery, o));
  EXPECT_EQ(motionMismatch(smooth, smooth), 0.0);
  EXPECT_GT(motionMismatch(smooth, rough), 10.0);
  EXPECT_GT(rough.heading_change_p50_deg, 10.0 * smooth.heading_change_p50_deg);
  EXPECT_LT(rough.heading_change_acf1, 0.0);  // the lead term's step-to-step chatter
  EXPECT_GT(smooth.heading_change_acf1, 0.5);
}

TEST(DriverFit, BadSimulationOptionsThrowNamingTheField) {
  DriverSimulationOptions o;
  o.steps = 2;
  try {
    simulateDriver({}, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("steps"), std::string::npos) << e.what();
  }
  o = DriverSimulationOptions{};
  o.speed_mps = -1.0;
  EXPECT_THROW(simulateDriver({}, o), std::invalid_argument);
}

}  // namespace
}  // namespace canyon::cosim
