// Tests of the WLS single-shot localization of eq. (loc_WLS) on paths built geometrically (true
// geometry is allowed in tests): LOS and first-order reflections off the walls y = +6, y = -24 and
// the ground, for a BS at (120, -21, 5) and the four roof arrays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "../LocalizationTestScene.h"
#include "tracker/localization/LocalizationMetrics.h"
#include "tracker/localization/OrientationCompensation.h"
#include "tracker/localization/PathSelection.h"
#include "tracker/localization/WlsLocalizer.h"

namespace canyon::tracker {

// ---------------------------------------------------------------------------------------------
// The test scene, shared with the other localization tests (declared there).

namespace {

using test_scene::firstOrderPaths;

using test_scene::kPoses;
using test_scene::Pose;

constexpr double kClockError = 7.3e-9;  // receiver clock error e, s

std::vector<GlobalPath> compensated(const std::vector<LocalizationPath>& paths, double heading,
                                    const LocalizationGeometry& g) {
  const CompensationResult c =
      compensateOrientation(paths, OrientationInput::trueOrientationForEvaluation(heading), g);
  EXPECT_TRUE(c.ok) << c.reason;
  return c.paths;
}

TEST(WlsLocalizer, ExactPathsGiveExactFixFused) {
  const LocalizationGeometry g;
  const WlsLocalizer wls(g);
  for (const Pose& pose : kPoses) {
    std::vector<int> kinds;
    std::vector<double> d_true;
    const std::vector<LocalizationPath> paths =
        firstOrderPaths(g, pose.centre, pose.heading, kClockError, false, &kinds, &d_true);
    ASSERT_GE(paths.size(), 8u);
    const WlsFix fix = wls.solve(compensated(paths, pose.heading, g));
    ASSERT_TRUE(fix.ok()) << fix.reason;
    EXPECT_LT((fix.position_m - pose.centre).norm(), 1e-6);
    // [o]_3 = v_c t_off = -v_c e
    EXPECT_NEAR(fix.c_t_off_m, -kSpeedOfLight_mps * kClockError, 1e-6);
    EXPECT_NEAR(fix.clock_error_s, kClockError, 1e-14);
    EXPECT_LT(fix.residual_rms_m, 1e-6);
    EXPECT_TRUE(fix.rejected_outliers.empty());
    EXPECT_EQ(fix.num_paths, static_cast<int>(paths.size()));
    for (const WlsPathUse& u : fix.used) {
      const size_t i = static_cast<size_t>(u.source_index);
      EXPECT_EQ(u.los, kinds[i] == test_scene::kLos);
      if (!u.los) {
        EXPECT_NEAR(u.d_theta_m, d_true[i], 1e-6);
      }
    }
  }
}

TEST(WlsLocalizer, ExactPathsGiveExactFixSingleArray) {
  const LocalizationGeometry g;
  for (const Pose& pose : kPoses) {
    const std::vector<LocalizationPath> paths =
        firstOrderPaths(g, pose.centre, pose.heading, kClockError, false, nullptr, nullptr);
    const std::vector<GlobalPath> global = compensated(paths, pose.heading, g);
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      WlsOptions o;
      o.array_mode = WlsArrayMode::kSingleArray;
      o.single_array_index = a;
      const WlsFix fix = WlsLocalizer(g, o).solve(global);
      ASSERT_TRUE(fix.ok()) << "array " << a << ": " << fix.reason;
      for (const WlsPathUse& u : fix.used) EXPECT_EQ(u.array, a);
      EXPECT_LT((fix.position_m - pose.centre).norm(), 1e-6) << "array " << a;
      EXPECT_NEAR(fix.c_t_off_m, -kSpeedOfLight_mps * kClockError, 1e-6) << "array " << a;
    }
  }
}

TEST(WlsLocalizer, VisibleOnlyPathsStillExact) {
  // Only paths in the front half-space of both arrays (what a real URA sees).
  const LocalizationGeometry g;
  const WlsLocalizer wls(g);
  for (const Pose& pose : kPoses) {
    const std::vector<LocalizationPath> paths =
        firstOrderPaths(g, pose.centre, pose.heading, -3e-9, true, nullptr, nullptr);
    const WlsFix fix = wls.solve(compensated(paths, pose.heading, g));
    ASSERT_TRUE(fix.ok()) << fix.reason;
    EXPECT_LT((fix.position_m - pose.centre).norm(), 1e-6);
    EXPECT_NEAR(fix.clock_error_s, -3e-9, 1e-14);
  }
}

// Eq. (loc_WLS) built independently here, solved by the normal equations.
TEST(WlsLocalizer, MatchesBruteForceNormalEquations) {
  const LocalizationGeometry g;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> angle_noise(0.0, degToRad(1.0));
  std::normal_distribution<double> delay_noise(0.0, 0.5e-9);
  WlsOptions o;
  o.reject_outliers = false;
  const WlsLocalizer wls(g, o);
  for (const Pose& pose : kPoses) {
    std::vector<LocalizationPath> paths =
        firstOrderPaths(g, pose.centre, pose.heading, kClockError, true, nullptr, nullptr);
    for (LocalizationPath& p : paths) {
      p.aoa_array_local.az_rad += angle_noise(rng);
      p.aoa_array_local.el_rad += angle_noise(rng);
      p.aod_bs_local.az_rad += angle_noise(rng);
      p.aod_bs_local.el_rad += angle_noise(rng);
      p.delay_rx_s += delay_noise(rng);
    }
    const std::vector<GlobalPath> gp = compensated(paths, pose.heading, g);
    const WlsFix fix = wls.solve(gp);
    ASSERT_TRUE(fix.ok()) << fix.reason;

    // Independent construction: unknowns [x, y, c t_off, d_l (non-LOS)].
    const int num = static_cast<int>(gp.size());
    std::vector<int> col(gp.size(), -1);
    int n = 3;
    for (int l = 0; l < num; ++l)
      if ((gp[l].theta + gp[l].phi).norm() >= o.los_column_tolerance) col[l] = n++;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3 * num, n);
    Eigen::VectorXd b(3 * num);
    double min_db = 1e300;
    for (const GlobalPath& p : gp) min_db = std::min(min_db, 20.0 * std::log10(p.gain_abs));
    for (int l = 0; l < num; ++l) {
      const GlobalPath& p = gp[l];
      const double w = 20.0 * std::log10(p.gain_abs) - min_db + 2.0;
      const double c = std::cos(pose.heading), s = std::sin(pose.heading);
      const Eigen::Vector2d& off = g.ego.arrays[p.array].offset_vehicle_m;
      const Eigen::Vector3d r_off(c * off.x() - s * off.y(), s * off.x() + c * off.y(),
                                  g.ego.height_m);
      const Eigen::Vector3d phi = unitVector(p.aod_global);
      const Eigen::Vector3d theta = unitVector(p.aoa_global);
      for (int k = 0; k < 3; ++k) {
        const int row = 3 * l + k;
        if (k < 2) a(row, k) = w;
        a(row, 2) = -w * phi(k);
        if (col[l] >= 0) a(row, col[l]) = w * (theta(k) + phi(k));
        b(row) =
            w * (g.bs.position_world_m(k) - r_off(k) + kSpeedOfLight_mps * p.delay_rx_s * phi(k));
      }
    }
    const Eigen::VectorXd o_hat = (a.transpose() * a).ldlt().solve(a.transpose() * b);
    EXPECT_NEAR(fix.position_m.x(), o_hat(0), 1e-7);
    EXPECT_NEAR(fix.position_m.y(), o_hat(1), 1e-7);
    EXPECT_NEAR(fix.c_t_off_m, o_hat(2), 1e-7);
    // And the system the localizer builds is the same (before weighting).
    const WlsSystem sys = wls.buildSystem(gp);
    Eigen::VectorXd row_w(3 * num);
    for (int l = 0; l < num; ++l) row_w.segment<3>(3 * l).setConstant(sys.path_weights(l));
    EXPECT_LT((Eigen::MatrixXd(row_w.asDiagonal() * sys.B) - a).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((row_w.cwiseProduct(sys.b) - b).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(WlsLocalizer, GainWeightsArePaperFormula) {
  const LocalizationGeometry g;
  std::vector<GlobalPath> gp(3);
  const double gains[3] = {1e-4, 1e-5, 3e-6};
  for (int i = 0; i < 3; ++i) {
    gp[i].gain_abs = gains[i];
    gp[i].gain_db = gainDb(gains[i]);
    gp[i].phi = Eigen::Vector3d(0, 1, -0.2).normalized();
    gp[i].theta = Eigen::Vector3d(1, 0, 0.1).normalized();
  }
  const WlsSystem sys = WlsLocalizer(g).buildSystem(gp);
  const double min_db = gainDb(3e-6);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(sys.path_weights(i), gainDb(gains[i]) - min_db + 2.0, 1e-12);
}

TEST(WlsLocalizer, DegenerateInputsGiveNoFixWithReason) {
  const LocalizationGeometry g;
  const WlsLocalizer wls(g);
  // No paths.
  {
    const WlsFix fix = wls.solve({});
    EXPECT_EQ(fix.status, WlsStatus::kTooFewPaths);
    EXPECT_FALSE(fix.reason.empty());
    EXPECT_TRUE(fix.position_m.allFinite());
  }
  const Pose& pose = kPoses[0];
  std::vector<int> kinds;
  const std::vector<LocalizationPath> paths =
      firstOrderPaths(g, pose.centre, pose.heading, kClockError, false, &kinds, nullptr);
  const std::vector<GlobalPath> gp = compensated(paths, pose.heading, g);
  // One reflection: 3 equations, 4 unknowns.
  for (size_t i = 0; i < gp.size(); ++i) {
    if (kinds[i] == test_scene::kLos) continue;
    const WlsFix fix = wls.solve({gp[i]});
    EXPECT_EQ(fix.status, WlsStatus::kTooFewPaths);
    EXPECT_NE(fix.reason.find("equations"), std::string::npos) << fix.reason;
    break;
  }
  // One LOS path: exactly determined (x, y, c t_off), a valid fix.
  for (size_t i = 0; i < gp.size(); ++i) {
    if (kinds[i] != test_scene::kLos) continue;
    WlsOptions o;
    const WlsFix fix = WlsLocalizer(g, o).solve({gp[i]});
    ASSERT_TRUE(fix.ok()) << fix.reason;
    EXPECT_LT((fix.position_m - pose.centre).norm(), 1e-6);
    break;
  }
  // One LOS path with horizontal directions: its z row vanishes, rank 2 for 3 unknowns.
  for (size_t i = 0; i < gp.size(); ++i) {
    if (kinds[i] != test_scene::kLos) continue;
    GlobalPath flat = gp[i];
    flat.phi.z() = 0.0;
    flat.theta.z() = 0.0;
    const WlsFix fix = wls.solve({flat});
    EXPECT_EQ(fix.status, WlsStatus::kIllConditioned);
    EXPECT_NE(fix.reason.find("rank"), std::string::npos) << fix.reason;
    EXPECT_TRUE(fix.position_m.allFinite());
    EXPECT_EQ(fix.position_m, Eigen::Vector2d::Zero());
    break;
  }
  // A fix outside the plausible region.
  {
    WlsOptions o;
    o.plausible_region.min_m = Eigen::Vector2d(0, 0);
    o.plausible_region.max_m = Eigen::Vector2d(50, 50);
    const WlsFix fix = WlsLocalizer(g, o).solve(gp);
    EXPECT_EQ(fix.status, WlsStatus::kImplausible);
    EXPECT_NE(fix.reason.find("plausible"), std::string::npos);
    // The default region is the whole plane: the same paths give a fix.
    EXPECT_TRUE(WlsLocalizer(g, WlsOptions{}).solve(gp).ok());
  }
  // A condition number bound below the system's.
  {
    WlsOptions o;
    o.max_condition_number = 1.01;
    const WlsFix fix = WlsLocalizer(g, o).solve(gp);
    EXPECT_EQ(fix.status, WlsStatus::kIllConditioned);
    EXPECT_GT(fix.condition_number, 1.01);
  }
  // Bad options.
  {
    WlsOptions o;
    o.weight_epsilon_db = -1.0;
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_NE(why.find("weight_epsilon_db"), std::string::npos);
    try {
      WlsLocalizer bad(g, o);
      ADD_FAILURE() << "bad options must throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("WlsOptions::weight_epsilon_db"), std::string::npos)
          << e.what();
    }
  }
  // Missing orientation: SingleShotLocalizer reports it; NaN paths are skipped.
  {
    SingleShotLocalizer ssl(g);
    const SingleShotResult r = ssl.step(0.0, paths, OrientationInput{});
    EXPECT_EQ(r.fix.status, WlsStatus::kNoOrientation);
    EXPECT_NE(r.fix.reason.find("heading"), std::string::npos);
    std::vector<LocalizationPath> bad(2, paths[0]);
    bad[0].delay_rx_s = std::nan("");
    bad[1].gain_abs = 0.0;
    const SingleShotResult r2 = ssl.step(0.0, bad, OrientationInput::estimated(0.0));
    EXPECT_EQ(r2.fix.status, WlsStatus::kTooFewPaths);
  }
}

TEST(WlsLocalizer, OutlierRejectionRemovesSecondOrderPath) {
  const LocalizationGeometry g;
  const Pose& pose = kPoses[0];
  std::vector<LocalizationPath> paths =
      firstOrderPaths(g, pose.centre, pose.heading, kClockError, true, nullptr, nullptr);
  LocalizationPath second;
  // BS -> wall y = +6 -> wall y = -24 -> front array: z-consistent, so the height rule keeps it.
  ASSERT_TRUE(
      test_scene::secondOrderPath(g, pose.centre, pose.heading, 0, 0, 1, kClockError, &second));
  second.gain_abs = paths[0].gain_abs;  // as strong as the LOS
  paths.push_back(second);
  const int second_index = static_cast<int>(paths.size()) - 1;
  const std::vector<GlobalPath> gp = compensated(paths, pose.heading, g);

  // Without rejection the residual gives it away: no fix...
  WlsOptions plain;
  plain.reject_outliers = false;
  const WlsFix inconsistent = WlsLocalizer(g, plain).solve(gp);
  EXPECT_EQ(inconsistent.status, WlsStatus::kInconsistent);
  EXPECT_NE(inconsistent.reason.find("residual"), std::string::npos);
  // ... or, with the residual check off too, a biased fix.
  plain.max_residual_rms_m = std::numeric_limits<double>::infinity();
  const WlsFix biased = WlsLocalizer(g, plain).solve(gp);
  ASSERT_TRUE(biased.ok()) << biased.reason;
  EXPECT_GT((biased.position_m - pose.centre).norm(), 0.1);

  const WlsFix fix = WlsLocalizer(g).solve(gp);
  ASSERT_TRUE(fix.ok()) << fix.reason;
  ASSERT_EQ(fix.rejected_outliers.size(), 1u);
  EXPECT_EQ(fix.rejected_outliers[0], second_index);
  EXPECT_LT((fix.position_m - pose.centre).norm(), 1e-6);
  std::printf("[ report ] second-order path: error without rejection %.3f m, with %.2e m\n",
              (biased.position_m - pose.centre).norm(), (fix.position_m - pose.centre).norm());
}

TEST(SingleShotLocalizer, AcquiresAndTracksDriftingClock) {
  const LocalizationGeometry g;
  SingleShotLocalizer ssl(g);
  const double e0 = 12e-9, drift = 0.05e-6;  // 0.05 ppm: 15 m/s in v_c t_off
  const double dt = 0.01, speed = 16.7;
  for (int k = 0; k < 200; ++k) {
    const double t = k * dt;
    const Eigen::Vector2d centre(40.0 + speed * t, -1.75);
    const double e = e0 + drift * t;
    const std::vector<LocalizationPath> paths =
        firstOrderPaths(g, centre, 0.0, e, true, nullptr, nullptr);
    const SingleShotResult r = ssl.step(t, paths, OrientationInput::estimated(0.0));
    ASSERT_TRUE(r.fix.ok()) << "step " << k << ": " << r.fix.reason;
    EXPECT_EQ(r.initial_access, k == 0);
    EXPECT_LT((r.fix.position_m - centre).norm(), 1e-6) << "step " << k;
    EXPECT_NEAR(r.fix.clock_error_s, e, 1e-14);
    // Every exact path passes the height rule with the predicted offset.
    for (const PathDecision& d : r.selection.decisions)
      EXPECT_EQ(d.reason, PathRejection::kSelected) << "step " << k;
    // The Kalman predictor starts with the drift's prior (0 +- the 15 m/s bound / sqrt 3) and
    // fixes of 0.5 m: within 0.5 m/s after 0.4 s.
    if (k > 40) {
      EXPECT_NEAR(ssl.clockDrift_mps(), -kSpeedOfLight_mps * drift, 0.5) << "step " << k;
    }
  }
}

// The failure seen on the authors' ds1 (steps 119-190): one fix 2.7 m off in its clock, inside
// the gate, made the old alpha-beta predictor (alpha = 1, beta = 0.3) take a drift of 80 m/s,
// and every later, correct fix was gated out. The Kalman predictor moves by its gain only.
TEST(SingleShotLocalizer, OneWrongClockInsideTheGateDoesNotLockOutTheRightOnes) {
  const LocalizationGeometry g;
  SingleShotLocalizer ssl(g);
  const double e0 = 12e-9, drift = -0.033e-6;  // -10 m/s, as ds1's export
  const double dt = 0.01, speed = 16.7;
  const double wrong_s = 2.7 / kSpeedOfLight_mps;
  for (int k = 0; k < 200; ++k) {
    const double t = k * dt;
    const Eigen::Vector2d centre(40.0 + speed * t, -1.75);
    const double e = e0 + drift * t + (k == 100 ? -wrong_s : 0.0);
    const SingleShotResult r =
        ssl.step(t, firstOrderPaths(g, centre, 0.0, e, true, nullptr, nullptr),
                 OrientationInput::estimated(0.0));
    ASSERT_TRUE(r.fix.ok()) << "step " << k << ": " << r.fix.reason;
    EXPECT_NEAR(r.fix.clock_error_s, e, 1e-14) << "step " << k;
  }
  EXPECT_NEAR(ssl.clockDrift_mps(), -kSpeedOfLight_mps * drift, 1.0);
}

// A predictor that went wrong (here: a clock that really jumped, as after a wrong
// re-acquisition) is not kept against clock_follow_after_rejections consistent fixes.
TEST(SingleShotLocalizer, ConsistentGatedFixesAreFollowed) {
  const LocalizationGeometry g;
  SingleShotOptions o;
  SingleShotLocalizer ssl(g, o);
  const double e0 = 12e-9, jump_s = 20.0 / kSpeedOfLight_mps;
  int rejected = 0, first_after = -1;
  for (int k = 0; k < 60; ++k) {
    const double t = k * 0.01;
    const Eigen::Vector2d centre(40.0 + 16.7 * t, -1.75);
    const double e = e0 + (k >= 30 ? jump_s : 0.0);
    const SingleShotResult r =
        ssl.step(t, firstOrderPaths(g, centre, 0.0, e, true, nullptr, nullptr),
                 OrientationInput::estimated(0.0));
    if (k >= 30 && !r.fix.ok()) ++rejected;
    if (k >= 30 && r.fix.ok() && first_after < 0) first_after = k;
  }
  EXPECT_EQ(rejected, o.clock_follow_after_rejections - 1);
  EXPECT_EQ(first_after, 30 + o.clock_follow_after_rejections - 1);
}

TEST(SingleShotLocalizer, ClockJumpIsGatedThenReacquired) {
  const LocalizationGeometry g;
  SingleShotOptions o;
  o.reacquire_after_no_fix = 3;
  SingleShotLocalizer ssl(g, o);
  const Eigen::Vector2d centre(90.0, -1.75);
  auto paths = [&](double e) { return firstOrderPaths(g, centre, 0.0, e, true, nullptr, nullptr); };
  ASSERT_TRUE(ssl.step(0.0, paths(5e-9), OrientationInput::estimated(0.0)).fix.ok());
  EXPECT_TRUE(ssl.clockAcquired());
  // A drift within the gate (0.2 ns = 6 cm per 10 ms step, gate 3 m + 5 m/s * 10 ms) is
  // followed; clock_confirm_fixes (5) such fixes confirm the clock.
  SingleShotResult r;
  for (int k = 1; k <= o.clock_confirm_fixes; ++k) {
    r = ssl.step(0.01 * k, paths(5e-9 + 0.2e-9 * k), OrientationInput::estimated(0.0));
    ASSERT_TRUE(r.fix.ok()) << r.fix.reason;
    EXPECT_NEAR(r.fix.clock_error_s, 5e-9 + 0.2e-9 * k, 1e-14);
  }
  const double t = 0.01 * (o.clock_confirm_fixes + 1);
  // A jump of 200 ns (60 m): the ground bounces alone would fit a fix with the new offset,
  // but a receiver clock cannot jump, so the fix is rejected by the clock gate.
  r = ssl.step(t, paths(206e-9), OrientationInput::estimated(0.0));
  EXPECT_EQ(r.fix.status, WlsStatus::kInconsistent);
  EXPECT_NE(r.fix.reason.find("clock offset"), std::string::npos) << r.fix.reason;
  EXPECT_EQ(r.fix.position_m, Eigen::Vector2d::Zero());
  EXPECT_TRUE(ssl.clockAcquired());
  // Two more steps without a fix make three: the offset is dropped and re-acquired.
  for (int k = 1; k <= 2; ++k) {
    EXPECT_FALSE(ssl.step(t + 0.01 * k, {}, OrientationInput::estimated(0.0)).fix.ok());
  }
  EXPECT_FALSE(ssl.clockAcquired());
  r = ssl.step(t + 0.03, paths(206e-9), OrientationInput::estimated(0.0));
  ASSERT_TRUE(r.fix.ok()) << r.fix.reason;
  EXPECT_TRUE(r.initial_access);
  EXPECT_NEAR(r.fix.clock_error_s, 206e-9, 1e-14);
  EXPECT_LT((r.fix.position_m - centre).norm(), 1e-6);
}

TEST(SingleShotLocalizer, UnconfirmedClockFollowsAJump) {
  // Right after the acquisition the clock may be the wrong one: a jump is followed.
  const LocalizationGeometry g;
  SingleShotLocalizer ssl(g, SingleShotOptions{});
  const Eigen::Vector2d centre(90.0, -1.75);
  auto paths = [&](double e) { return firstOrderPaths(g, centre, 0.0, e, true, nullptr, nullptr); };
  ASSERT_TRUE(ssl.step(0.0, paths(5e-9), OrientationInput::estimated(0.0)).fix.ok());
  const SingleShotResult r = ssl.step(0.01, paths(205e-9), OrientationInput::estimated(0.0));
  ASSERT_TRUE(r.fix.ok()) << r.fix.reason;
  EXPECT_NEAR(r.fix.clock_error_s, 205e-9, 1e-14);
}

TEST(SingleShotLocalizer, ClockGateOffFollowsAJump) {
  // With the gate off (the paper's behaviour) the height rule rejects the LOS and wall paths
  // (their z equation fails by |[phi]_3| 60 m), the ground bounces still fit (D != 0), and the
  // WLS on them recovers the new offset at once.
  const LocalizationGeometry g;
  SingleShotOptions o;
  o.clock_gate_m = std::numeric_limits<double>::infinity();
  SingleShotLocalizer ssl(g, o);
  const Eigen::Vector2d centre(90.0, -1.75);
  auto paths = [&](double e) { return firstOrderPaths(g, centre, 0.0, e, true, nullptr, nullptr); };
  ASSERT_TRUE(ssl.step(0.0, paths(5e-9), OrientationInput::estimated(0.0)).fix.ok());
  const SingleShotResult r = ssl.step(0.01, paths(205e-9), OrientationInput::estimated(0.0));
  ASSERT_TRUE(r.fix.ok()) << r.fix.reason;
  EXPECT_FALSE(r.initial_access);
  int rejected = 0;
  for (const PathDecision& d : r.selection.decisions)
    rejected += d.reason == PathRejection::kHeightRule ? 1 : 0;
  EXPECT_GT(rejected, 0);
  EXPECT_NEAR(r.fix.clock_error_s, 205e-9, 1e-14);
  EXPECT_LT((r.fix.position_m - centre).norm(), 1e-6);
}

TEST(SingleShotLocalizer, OptionsValidation) {
  SingleShotOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.clock_gate_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("clock_gate_m"), std::string::npos) << why;
  o = SingleShotOptions{};
  o.clock_gate_growth_mps = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("clock_gate_growth_mps"), std::string::npos) << why;
  o = SingleShotOptions{};
  o.clock_confirm_fixes = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("clock_confirm_fixes"), std::string::npos) << why;
}

TEST(WlsLocalizer, PositionDopIsTheCovarianceOfUnitRowNoise) {
  // Unit weights: the estimator is ordinary least squares, cov(o) = (B^T B)^{-1} for unit iid
  // noise on b, and the position DOP is the root of the trace of its x, y block.
  const LocalizationGeometry g;
  const Eigen::Vector2d centre(90.0, -1.75);
  const std::vector<GlobalPath> all =
      compensated(firstOrderPaths(g, centre, 0.0, 0.0, true, nullptr, nullptr), 0.0, g);
  WlsOptions unit;
  unit.use_gain_weights = false;
  unit.reject_outliers = false;
  const WlsLocalizer wls(g, unit);
  const WlsFix fix = wls.solve(all);
  ASSERT_TRUE(fix.ok()) << fix.reason;
  const WlsSystem sys = wls.buildSystem(all);
  const Eigen::MatrixXd cov = (sys.B.transpose() * sys.B).inverse();
  EXPECT_NEAR(fix.position_dop, std::sqrt(cov(0, 0) + cov(1, 1)), 1e-9 * fix.position_dop);
  // The gate.
  WlsOptions strict = unit;
  strict.max_position_dop = 0.5 * fix.position_dop;
  const WlsFix rejected = WlsLocalizer(g, strict).solve(all);
  EXPECT_EQ(rejected.status, WlsStatus::kIllConditioned);
  EXPECT_NE(rejected.reason.find("position DOP"), std::string::npos) << rejected.reason;
}

// Single-array versus fused accuracy with F-MOMP-like noise (numbers for the report).
TEST(WlsLocalizer, FusedIsMoreAccurateThanSingleArrays) {
  const LocalizationGeometry g;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> aoa(0.0, degToRad(1.5)), aod(0.0, degToRad(0.5)),
      delay(0.0, 0.3e-9);
  std::uniform_real_distribution<double> xs(30.0, 210.0), hs(-0.05, 0.05);
  PositionErrorRecorder rec;
  for (int run = 0; run < 400; ++run) {
    const Eigen::Vector2d centre(xs(rng), -1.75);
    const double heading = hs(rng);
    std::vector<LocalizationPath> paths =
        firstOrderPaths(g, centre, heading, kClockError, true, nullptr, nullptr);
    for (LocalizationPath& p : paths) {
      p.aoa_array_local.az_rad += aoa(rng);
      p.aoa_array_local.el_rad += aoa(rng);
      p.aod_bs_local.az_rad += aod(rng);
      p.aod_bs_local.el_rad += aod(rng);
      p.delay_rx_s += delay(rng);
    }
    const std::vector<GlobalPath> gp = compensated(paths, heading, g);
    const WlsFix fused = WlsLocalizer(g).solve(gp);
    if (fused.ok())
      rec.add("fused", fused.position_m, centre);
    else
      rec.addNoFix("fused");
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      WlsOptions o;
      o.array_mode = WlsArrayMode::kSingleArray;
      o.single_array_index = a;
      const WlsFix f = WlsLocalizer(g, o).solve(gp);
      const std::string name = "array" + std::to_string(a);
      if (f.ok())
        rec.add(name, f.position_m, centre);
      else
        rec.addNoFix(name);
    }
  }
  for (const std::string& name : rec.estimators()) {
    const ErrorStatistics s = rec.statistics(name);
    std::printf("[ report ] %-7s p50 %.3f p80 %.3f p95 %.3f mean %.3f m, fixes %d, no fix %d\n",
                name.c_str(), s.p50, s.p80, s.p95, s.mean, s.count, rec.noFixCount(name));
  }
  const ErrorStatistics fused = rec.statistics("fused");
  EXPECT_EQ(rec.noFixCount("fused"), 0);
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const ErrorStatistics s = rec.statistics("array" + std::to_string(a));
    if (s.count > 0) {
      EXPECT_LT(fused.p80, s.p80) << "array " << a;
    }
  }
}

}  // namespace
}  // namespace canyon::tracker
