// UKF baseline in the manner of Bader et al. 2024: LOS / single-bounce identification, geometric
// measurement model, odometry. Synthetic tracks with noisy path parameters (fixed seeds).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "../LocalizationTestScene.h"
#include "channel/radio/Ura.h"
#include "tracker/filters/Ukf.h"
#include "tracker/localization/LocalizationMetrics.h"

namespace canyon::tracker {

namespace {

constexpr int kLosKind = 0;

// Truth with the UKF's own process model and noise.
UkfState propagate(const UkfState& s, double dt, double a, double w, double nb, double nd) {
  const double c = std::cos(s(kUkfHeading)), sn = std::sin(s(kUkfHeading)), h = 0.5 * dt * dt;
  UkfState n = s;
  n(kUkfX) += s(kUkfV) * c * dt + h * (a * c - s(kUkfV) * w * sn);
  n(kUkfY) += s(kUkfV) * sn * dt + h * (a * sn + s(kUkfV) * w * c);
  n(kUkfV) += a * dt;
  n(kUkfHeading) += w * dt;
  n(kUkfB) += s(kUkfBDot) * dt + nb;
  n(kUkfBDot) += nd;
  return n;
}

// Paths of the truth state with Gaussian noise of the UKF's measurement sigmas.
std::vector<LocalizationPath> noisyPaths(const LocalizationGeometry& g, const UkfState& truth,
                                         const UkfOptions& o, std::mt19937_64& rng,
                                         std::vector<int>* kinds) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<LocalizationPath> paths =
      test_scene::firstOrderPaths(g, truth.head<2>(), truth(kUkfHeading),
                                  -truth(kUkfB) / kSpeedOfLight_mps, true, kinds, nullptr);
  for (LocalizationPath& p : paths) {
    p.delay_rx_s += o.range_sd_m / kSpeedOfLight_mps * n(rng);
    p.aod_bs_local.az_rad += o.aod_sd_rad * n(rng);
    p.aod_bs_local.el_rad += o.aod_sd_rad * n(rng);
    p.aoa_array_local.az_rad += o.aoa_sd_rad * n(rng);
    p.aoa_array_local.el_rad += o.aoa_sd_rad * n(rng);
  }
  return paths;
}

UkfState errorOf(const UkfState& estimate, const UkfState& truth) {
  UkfState e = estimate - truth;
  e(kUkfHeading) = radio::wrapToPi(e(kUkfHeading));
  return e;
}

TEST(BaderUkf, IdentifiesLosAndSingleBounceAndTracks) {
  const LocalizationGeometry g;
  const UkfOptions o;
  BaderUkf ukf(g, o);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  UkfState truth;
  truth << 40.0, -1.75, 16.7, 0.01, 3.0, 5.0;
  UkfPrior prior;
  prior.position_m = truth.head<2>() + Eigen::Vector2d(0.8, -0.6);
  prior.speed_mps = 16.0;
  prior.heading_rad = truth(kUkfHeading) + degToRad(2.0);
  prior.c_t_off_m = truth(kUkfB) - 0.7;
  ukf.initialize(prior);
  const double dt = 0.01;
  int los = 0, single = 0;
  double err_sum = 0.0, heading_err = 0.0;
  int err_count = 0;
  for (int k = 0; k < 300; ++k) {
    truth = propagate(truth, dt, 0.0, 0.0, 0.0, 0.0);
    Odometry odo;
    odo.speed_mps = truth(kUkfV) + 0.1 * n(rng);
    ukf.predict(dt, odo);
    ukf.updateOdometry(odo);
    std::vector<int> kinds;
    std::vector<LocalizationPath> paths = noisyPaths(g, truth, o, rng, &kinds);
    // A second-order path (BS -> wall y = +6 -> wall y = -24 -> front array) as strong as any.
    LocalizationPath second;
    const bool has_second =
        test_scene::secondOrderPath(g, truth.head<2>(), truth(kUkfHeading), 0, 0, 1,
                                    -truth(kUkfB) / kSpeedOfLight_mps, &second);
    if (has_second) {
      second.gain_abs = paths[0].gain_abs;
      paths.push_back(second);
    }
    const UkfUpdateReport r = ukf.updatePaths(paths);
    ASSERT_EQ(r.roles.size(), paths.size());
    for (size_t i = 0; i < kinds.size(); ++i) {
      if (r.roles[i] == UkfPathRole::kLos) {
        EXPECT_EQ(kinds[i], kLosKind) << "step " << k;
        ++los;
      }
      if (r.roles[i] == UkfPathRole::kSingleBounce) {
        EXPECT_NE(kinds[i], kLosKind);
        ++single;
      }
    }
    if (has_second && k > 20) {
      EXPECT_NE(r.roles.back(), UkfPathRole::kSingleBounce) << "step " << k;
      EXPECT_NE(r.roles.back(), UkfPathRole::kLos);
    }
    if (k >= 100) {
      err_sum += (ukf.position() - truth.head<2>()).norm();
      heading_err = std::max(heading_err, std::abs(errorOf(ukf.state(), truth)(kUkfHeading)));
      ++err_count;
    }
  }
  EXPECT_GT(los, 300);
  EXPECT_GT(single, 300);
  const double mean_err = err_sum / err_count;
  EXPECT_LT(mean_err, 0.3);
  EXPECT_LT(heading_err, degToRad(1.0));
  EXPECT_NEAR(ukf.cTOff_m(), truth(kUkfB), 0.5);
  std::printf(
      "[ report ] UKF track: mean position error %.3f m, max heading error %.3f deg, "
      "LOS updates %d, single-bounce updates %d\n",
      mean_err, radToDeg(heading_err), los, single);
}

TEST(BaderUkf, NeesWithinChiSquareBounds) {
  constexpr int kRuns = 40, kSteps = 150;
  const LocalizationGeometry g;
  UkfOptions o;
  o.gate_probability = 1.0;  // the filter's own consistency
  o.selection.height_rule = HeightRule::kOff;
  const double dt = 0.01, odo_sd = 0.1;
  UkfPrior prior;
  prior.position_sd_m = 1.0;
  prior.speed_sd_mps = 1.0;
  prior.heading_sd_rad = 0.03;
  prior.c_t_off_sd_m = 1.0;
  prior.drift_sd_mps = 15.0;
  std::mt19937_64 rng(777);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> anees(kSteps, 0.0);
  for (int run = 0; run < kRuns; ++run) {
    UkfState mean;
    mean << 30.0 + 100.0 * run / kRuns, -1.75, 16.7, 0.0, 2.0, 0.0;
    UkfState sd;
    sd << prior.position_sd_m, prior.position_sd_m, prior.speed_sd_mps, prior.heading_sd_rad,
        prior.c_t_off_sd_m, prior.drift_sd_mps;
    UkfState truth = mean;
    for (int i = 0; i < kUkfStateSize; ++i) truth(i) += sd(i) * n(rng);
    prior.position_m = mean.head<2>();
    prior.speed_mps = mean(kUkfV);
    prior.heading_rad = mean(kUkfHeading);
    prior.c_t_off_m = mean(kUkfB);
    prior.drift_mps = mean(kUkfBDot);
    BaderUkf ukf(g, o);
    ukf.initialize(prior);
    const double qb = o.clock_offset_noise_m_per_sqrt_s, qd = o.clock_drift_noise_mps_per_sqrt_s;
    for (int k = 0; k < kSteps; ++k) {
      // Clock noise with the filter's Q: var b = qb^2 dt + qd^2 dt^3 / 3,
      // cov(b, b_dot) = qd^2 dt^2 / 2, var b_dot = qd^2 dt.
      const double u1 = n(rng), u2 = n(rng), u3 = n(rng);
      const double nd = qd * std::sqrt(dt) * u1;
      const double nb =
          qb * std::sqrt(dt) * u2 + qd * dt * std::sqrt(dt) * (0.5 * u1 + u3 / std::sqrt(12.0));
      truth = propagate(truth, dt, o.accel_sd_mps2 * n(rng), o.yaw_rate_sd_radps * n(rng), nb, nd);
      Odometry odo;
      odo.speed_mps = truth(kUkfV) + odo_sd * n(rng);
      odo.speed_sd_mps = odo_sd;
      ukf.predict(dt, odo);
      ukf.updateOdometry(odo);
      ukf.updatePaths(noisyPaths(g, truth, o, rng, nullptr));
      anees[k] += normalizedEstimationErrorSquared(errorOf(ukf.state(), truth),
                                                   Eigen::MatrixXd(ukf.covariance())) /
                  kRuns;
    }
  }
  const int dof = kUkfStateSize * kRuns;
  const double lo = chiSquareQuantile(0.025, dof) / kRuns;
  const double hi = chiSquareQuantile(0.975, dof) / kRuns;
  int inside = 0;
  double mean_anees = 0.0;
  for (double a : anees) {
    inside += (a >= lo && a <= hi) ? 1 : 0;
    mean_anees += a / kSteps;
  }
  const double fraction = static_cast<double>(inside) / kSteps;
  std::printf(
      "[ report ] UKF NEES: mean ANEES %.3f (dof 6), %.1f%% of steps inside the 95%% "
      "bounds [%.3f, %.3f], %d runs x %d steps\n",
      mean_anees, 100.0 * fraction, lo, hi, kRuns, kSteps);
  // The single-bounce model is nonlinear in the DoD / delay noise: over seeds the ANEES is
  // 6.0-6.7 (mildly overconfident); this seed gives about 6.05.
  EXPECT_GT(fraction, 0.8);
  EXPECT_NEAR(mean_anees, 6.0, 0.9);
}

TEST(BaderUkf, LosOnlyAndOptions) {
  const LocalizationGeometry g;
  UkfOptions o;
  o.use_single_bounce = false;
  BaderUkf ukf(g, o);
  EXPECT_FALSE(ukf.initialized());
  EXPECT_TRUE(ukf.updatePaths({}).roles.empty());
  UkfPrior prior;
  prior.position_m = Eigen::Vector2d(80, -1.75);
  prior.speed_mps = 10.0;
  ukf.initialize(prior);
  UkfState truth;
  truth << 80, -1.75, 10.0, 0.0, 0.0, 0.0;
  std::mt19937_64 rng(5);
  std::vector<int> kinds;
  const UkfUpdateReport r = ukf.updatePaths(noisyPaths(g, truth, o, rng, &kinds));
  EXPECT_GT(r.num_los, 0);
  EXPECT_EQ(r.num_single_bounce, 0);
  for (size_t i = 0; i < kinds.size(); ++i) {
    if (kinds[i] != kLosKind) {
      EXPECT_EQ(r.roles[i], UkfPathRole::kUnused);
    }
  }
  EXPECT_FALSE(ukf.updateOdometry(Odometry{}));

  std::string why;
  EXPECT_TRUE(UkfOptions{}.IsValid(&why)) << why;
  UkfOptions bad;
  bad.aoa_sd_rad = 0.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("aoa_sd_rad"), std::string::npos);
}

}  // namespace
}  // namespace canyon::tracker
