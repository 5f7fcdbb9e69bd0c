// EKF baseline [x, y, v, varpi] with single-shot fixes: convergence, NEES consistency over Monte
// Carlo runs (fixed seed), gating.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "channel/radio/Ura.h"
#include "tracker/filters/Ekf.h"
#include "tracker/localization/LocalizationMetrics.h"

namespace canyon::tracker {
namespace {

// The EKF's own motion model with its process noise: s' = f(s) + G(s) [a; w].
EkfState propagate(const EkfState& s, double dt, double a, double w) {
  const double c = std::cos(s(3)), sn = std::sin(s(3)), h = 0.5 * dt * dt;
  EkfState n = s;
  n(0) += s(2) * c * dt + h * (a * c - s(2) * w * sn);
  n(1) += s(2) * sn * dt + h * (a * sn + s(2) * w * c);
  n(2) += a * dt;
  n(3) += w * dt;
  return n;
}

EkfState errorOf(const EkfState& estimate, const EkfState& truth) {
  EkfState e = estimate - truth;
  e(3) = radio::wrapToPi(e(3));
  return e;
}

TEST(PoseEkf, ConvergesOnConstantVelocityTrack) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const double dt = 0.01, v = 16.7, heading = 0.02;
  EkfOptions o;
  o.fix_sd_m = 1.0;
  PoseEkf ekf(o);
  EkfState truth;
  truth << 20.0, -1.75, v, heading;
  EkfPrior prior;
  prior.speed_mps = 14.0;
  prior.speed_sd_mps = 5.0;
  prior.heading_rad = 0.0;
  prior.heading_sd_rad = 0.1;
  ekf.initialize(truth.head<2>() + Eigen::Vector2d(n(rng), n(rng)), prior);
  double sum_err = 0.0;
  int count = 0;
  for (int k = 1; k <= 400; ++k) {
    truth = propagate(truth, dt, 0.0, 0.0);
    ekf.predict(dt);
    const EkfUpdateStatus st = ekf.update(truth.head<2>() + Eigen::Vector2d(n(rng), n(rng)));
    EXPECT_NE(st, EkfUpdateStatus::kBadInput);
    if (k > 200) {
      sum_err += (ekf.position() - truth.head<2>()).norm();
      ++count;
    }
  }
  EXPECT_LT(sum_err / count, 0.4);
  EXPECT_NEAR(ekf.speed(), v, 0.5);
  EXPECT_NEAR(ekf.heading(), heading, degToRad(2.0));
  std::printf("[ report ] EKF CV track, 1 m fixes: mean position error %.3f m (last 2 s)\n",
              sum_err / count);
}

// The paper's single-shot pose (fix and VO-ChAT heading) with the odometer and gyroscope: on a
// curving track the heading error is the heading measurement's, not the fixes' (1 m fixes at
// 100 Hz give about a degree), and the position error shrinks with the known speed.
TEST(PoseEkf, HeadingSpeedAndGyroMeasurementsTightenTheTrack) {
  const double dt = 0.01, v = 16.7, yaw_rate = 0.05;
  const auto run = [&](bool with_sensors, double* pos_err, double* head_err) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> n(0.0, 1.0);
    PoseEkf ekf{EkfOptions{}};
    EkfState truth;
    truth << 20.0, -1.75, v, 0.0;
    EkfPrior prior;
    prior.speed_mps = with_sensors ? v : 0.0;
    prior.speed_sd_mps = with_sensors ? 0.1 : 10.0;
    ekf.initialize(truth.head<2>() + Eigen::Vector2d(n(rng), n(rng)), prior);
    double sp = 0.0, sh = 0.0;
    int count = 0;
    for (int k = 1; k <= 400; ++k) {
      truth = propagate(truth, dt, 0.0, yaw_rate);
      ekf.predict(dt, with_sensors ? yaw_rate + 0.01 * n(rng) : std::nan(""));
      ekf.update(truth.head<2>() + Eigen::Vector2d(n(rng), n(rng)));
      if (with_sensors) {
        EXPECT_EQ(ekf.updateHeading(truth(3) + degToRad(0.3) * n(rng), degToRad(0.3)),
                  EkfUpdateStatus::kAccepted);
        EXPECT_EQ(ekf.updateSpeed(v + 0.1 * n(rng), 0.1), EkfUpdateStatus::kAccepted);
      }
      if (k > 200) {
        sp += (ekf.position() - truth.head<2>()).norm();
        sh += std::abs(radio::wrapToPi(ekf.heading() - truth(3)));
        ++count;
      }
    }
    *pos_err = sp / count;
    *head_err = radToDeg(sh / count);
  };
  double p0 = 0, h0 = 0, p1 = 0, h1 = 0;
  run(false, &p0, &h0);
  run(true, &p1, &h1);
  EXPECT_LT(h1, 0.2);     // deg: the heading measurement's 0.3 deg sigma, averaged by the gyro
  EXPECT_GT(h0, 3 * h1);  // from the fixes alone
  EXPECT_LT(p1, 0.75 * p0);
  std::printf(
      "[ report ] EKF curve, fixes only: %.3f m, %.3f deg; with heading, speed, gyro: "
      "%.3f m, %.3f deg\n",
      p0, h0, p1, h1);
  // Bad inputs are refused, the state unchanged.
  PoseEkf ekf{EkfOptions{}};
  EXPECT_EQ(ekf.updateHeading(0.0, 0.01), EkfUpdateStatus::kNotInitialised);
  ekf.initialize(Eigen::Vector2d(1.0, 2.0), EkfPrior{});
  EXPECT_EQ(ekf.updateSpeed(std::nan(""), 0.1), EkfUpdateStatus::kBadInput);
  EXPECT_EQ(ekf.updateHeading(0.1, 0.0), EkfUpdateStatus::kBadInput);
  // A heading innovation across +-pi is wrapped: 179 deg measured at -179 deg moves 2 deg.
  PoseEkf wrap{EkfOptions{}};
  EkfPrior at;
  at.heading_rad = degToRad(-179.0);
  wrap.initialize(Eigen::Vector2d::Zero(), at);
  wrap.updateHeading(degToRad(179.0), 1e-6);
  EXPECT_NEAR(std::abs(radToDeg(wrap.heading())), 179.0, 1e-3);
}

TEST(PoseEkf, NeesWithinChiSquareBounds) {
  constexpr int kRuns = 100, kSteps = 300;
  const double dt = 0.01;
  EkfOptions o;
  o.accel_sd_mps2 = 1.0;
  o.yaw_rate_sd_radps = 0.1;
  o.fix_sd_m = 1.0;
  o.gate_probability = 1.0;  // consistency of the filter itself
  EkfPrior prior;
  prior.position_sd_m = o.fix_sd_m;
  prior.speed_mps = 16.7;
  prior.speed_sd_mps = 2.0;
  prior.heading_rad = 0.0;
  prior.heading_sd_rad = 0.05;
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> anees(kSteps, 0.0);
  for (int run = 0; run < kRuns; ++run) {
    EkfState truth;
    truth << 30.0 + o.fix_sd_m * n(rng), -1.75 + o.fix_sd_m * n(rng),
        prior.speed_mps + prior.speed_sd_mps * n(rng),
        prior.heading_rad + prior.heading_sd_rad * n(rng);
    PoseEkf ekf(o);
    // The first fix is truth + noise, so truth ~ N(fix, sd^2): the prior is consistent.
    ekf.initialize(truth.head<2>() + o.fix_sd_m * Eigen::Vector2d(n(rng), n(rng)), prior);
    for (int k = 0; k < kSteps; ++k) {
      truth = propagate(truth, dt, o.accel_sd_mps2 * n(rng), o.yaw_rate_sd_radps * n(rng));
      ekf.predict(dt);
      ekf.update(truth.head<2>() + o.fix_sd_m * Eigen::Vector2d(n(rng), n(rng)));
      anees[k] += normalizedEstimationErrorSquared(errorOf(ekf.state(), truth),
                                                   Eigen::MatrixXd(ekf.covariance())) /
                  kRuns;
    }
  }
  // Per step, N * ANEES ~ chi-square(4 N): 95% two-sided bounds.
  const double lo = chiSquareQuantile(0.025, 4 * kRuns) / kRuns;
  const double hi = chiSquareQuantile(0.975, 4 * kRuns) / kRuns;
  int inside = 0;
  double mean = 0.0;
  for (double a : anees) {
    inside += (a >= lo && a <= hi) ? 1 : 0;
    mean += a / kSteps;
  }
  const double fraction = static_cast<double>(inside) / kSteps;
  std::printf(
      "[ report ] EKF NEES: mean ANEES %.3f (dof 4), %.1f%% of steps inside the 95%% "
      "bounds [%.3f, %.3f], %d runs x %d steps\n",
      mean, 100.0 * fraction, lo, hi, kRuns, kSteps);
  EXPECT_GT(fraction, 0.85);
  EXPECT_NEAR(mean, 4.0, 0.4);
}

TEST(PoseEkf, GatesOutliersAndRecentresAfterARun) {
  EkfOptions o;
  o.max_consecutive_rejections = 3;
  PoseEkf ekf(o);
  EXPECT_EQ(ekf.update(Eigen::Vector2d(0, 0)), EkfUpdateStatus::kNotInitialised);
  EkfPrior prior;
  prior.speed_mps = 10.0;
  prior.speed_sd_mps = 0.5;
  ekf.initialize(Eigen::Vector2d(50, 0), prior);
  for (int k = 0; k < 100; ++k) {
    ekf.predict(0.01);
    ekf.update(Eigen::Vector2d(50 + 0.1 * (k + 1), 0));
  }
  const EkfState before = ekf.state();
  double nis = 0.0;
  ekf.predict(0.01);
  const EkfState predicted = ekf.state();
  EXPECT_EQ(ekf.update(Eigen::Vector2d(80, 20), &nis), EkfUpdateStatus::kGated);
  EXPECT_GT(nis, 13.8);
  EXPECT_EQ(ekf.state(), predicted);  // a gated fix changes nothing
  EXPECT_GT(before(0), 59.0);
  EXPECT_EQ(ekf.update(Eigen::Vector2d(80, 20)), EkfUpdateStatus::kGated);
  EXPECT_EQ(ekf.update(Eigen::Vector2d(80, 20)), EkfUpdateStatus::kGated);
  EXPECT_EQ(ekf.update(Eigen::Vector2d(80, 20)), EkfUpdateStatus::kRecentred);
  EXPECT_NEAR(ekf.position().x(), 80.0, 1e-12);
  EXPECT_EQ(ekf.consecutiveRejections(), 0);
  EXPECT_EQ(ekf.update(Eigen::Vector2d(std::nan(""), 0)), EkfUpdateStatus::kBadInput);
}

TEST(PoseEkf, OptionsValidation) {
  EkfOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.fix_sd_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("fix_sd_m"), std::string::npos);
  o = EkfOptions{};
  o.gate_probability = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
}

}  // namespace
}  // namespace canyon::tracker

namespace canyon::tracker {
namespace {

// d f / d x by central differences, column by column.
template <int N, class F>
Eigen::Matrix<double, 4, N> numericalJacobian(const F& f, const Eigen::Matrix<double, N, 1>& x0) {
  Eigen::Matrix<double, 4, N> j;
  for (int k = 0; k < N; ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(x0(k)));
    Eigen::Matrix<double, N, 1> xp = x0, xm = x0;
    xp(k) += h;
    xm(k) -= h;
    j.col(k) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return j;
}

TEST(PoseEkf, MotionJacobiansMatchNumericalDerivatives) {
  for (const EkfState& s : {EkfState(110.0, -1.75, 16.7, 0.02), EkfState(-3.0, 2.0, 4.0, 2.5),
                            EkfState(0.0, 0.0, 0.0, -1.0)}) {
    for (double dt_s : {0.01, 0.5}) {
      SCOPED_TRACE(::testing::Message() << "s = " << s.transpose() << ", dt = " << dt_s);
      const auto f = [&](const EkfState& x) { return ekfMotion(x, dt_s); };
      EXPECT_TRUE(ekfMotionJacobian(s, dt_s).isApprox(numericalJacobian<4>(f, s), 1e-7))
          << ekfMotionJacobian(s, dt_s) << "\nvs\n"
          << numericalJacobian<4>(f, s);
      const auto g = [&](const Eigen::Vector2d& aw) { return ekfMotion(s, dt_s, aw(0), aw(1)); };
      const Eigen::Matrix<double, 4, 2> g_num = numericalJacobian<2>(g, Eigen::Vector2d::Zero());
      EXPECT_LT((ekfNoiseJacobian(s, dt_s) - g_num).norm(), 1e-8 * (1.0 + g_num.norm()))
          << ekfNoiseJacobian(s, dt_s) << "\nvs\n"
          << g_num;
    }
  }
}

TEST(PoseEkf, MeasurementOfTheFilterIsThePositionItself) {
  // z = H s with H = [I_2 0]: a fix equal to the predicted position changes nothing but P.
  PoseEkf ekf;
  ekf.initialize(Eigen::Vector2d(110.0, -1.75), EkfPrior{1.0, 16.0, 1.0, 0.0, 0.1});
  ekf.predict(0.01);
  const EkfState before = ekf.state();
  ASSERT_EQ(ekf.update(before.head<2>()), EkfUpdateStatus::kAccepted);
  EXPECT_TRUE(ekf.state().isApprox(before, 1e-12)) << ekf.state().transpose();
}

TEST(PoseEkf, BadOptionsThrowNamingTheField) {
  EkfOptions o;
  o.fix_sd_m = -1.0;
  try {
    PoseEkf ekf(o);
    ADD_FAILURE() << "bad options must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fix_sd_m"), std::string::npos) << e.what();
  }
  for (const char* field : {"fix_row_sd_m", "heading_sd_rad", "gyro_sd_radps"}) {
    EkfOptions b;
    if (std::string(field) == "fix_row_sd_m") b.fix_row_sd_m = 0.0;
    if (std::string(field) == "heading_sd_rad") b.heading_sd_rad = std::nan("");
    if (std::string(field) == "gyro_sd_radps") b.gyro_sd_radps = -1.0;
    std::string why;
    EXPECT_FALSE(b.IsValid(&why));
    EXPECT_NE(why.find(field), std::string::npos) << why;
  }
}

}  // namespace
}  // namespace canyon::tracker
