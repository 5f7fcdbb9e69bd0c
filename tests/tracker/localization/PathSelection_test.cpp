// Path selection of Sec. III-C: the height rule's algebra, what it keeps and rejects, the gain
// thresholds and the adapter from F-MOMP's output.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "../LocalizationTestScene.h"
#include "tracker/fmomp/ChannelEstimate.h"
#include "tracker/localization/OrientationCompensation.h"
#include "tracker/localization/PathSelection.h"

namespace canyon::tracker {

namespace {

constexpr int kLos = 0, kGround = 3;                                // test_scene path kinds
constexpr int kPlaneNorth = 0, kPlaneGround = 2, kPlaneCanopy = 3;  // test_scene planes
constexpr double kClockError = -4e-9;
const double kCTOff = -kSpeedOfLight_mps * kClockError;  // v_c t_off = -v_c e

std::vector<GlobalPath> global(const std::vector<LocalizationPath>& paths, double heading,
                               const LocalizationGeometry& g) {
  return compensateOrientation(paths, OrientationInput::estimated(heading), g).paths;
}

TEST(PathSelection, HeightRuleAlgebraGivesTrueScatterDistance) {
  const LocalizationGeometry g;
  const Eigen::Vector2d centre(90.0, -1.75);
  std::vector<int> kinds;
  std::vector<double> d_true;
  const std::vector<GlobalPath> gp = global(
      test_scene::firstOrderPaths(g, centre, 0.0, kClockError, false, &kinds, &d_true), 0.0, g);
  PathSelectionOptions o;
  int ground = 0, los = 0;
  for (size_t i = 0; i < gp.size(); ++i) {
    const HeightRuleEvaluation e = evaluateHeightRule(gp[i], kCTOff, g, o);
    // R_l = v_c delay_rx + v_c t_off is the true path length.
    const double true_length = kSpeedOfLight_mps * (gp[i].delay_rx_s - kClockError);
    EXPECT_NEAR(e.range_m, true_length, 1e-6);
    if (kinds[i] == kGround) {
      // d-hat = ([phi]_3 R + [r_B]_3 - h_v) / ([phi]_3 + [theta]_3) is the distance to the
      // ground bounce.
      EXPECT_NEAR(e.d_theta_m, d_true[i], 1e-6);
      EXPECT_FALSE(e.degenerate);
      EXPECT_NEAR(e.residual_m, 0.0, 1e-9);
      ++ground;
    } else {
      // LOS and vertical walls: D = N = 0.
      EXPECT_NEAR(e.denominator, 0.0, 1e-12);
      EXPECT_NEAR(e.numerator_m, 0.0, 1e-9);
      EXPECT_TRUE(e.pass);
      if (kinds[i] == kLos) ++los;
    }
  }
  EXPECT_EQ(ground, 4);
  EXPECT_EQ(los, 4);
}

TEST(PathSelection, HeightRuleKeepsFirstOrderAndRejectsInconsistentPaths) {
  const LocalizationGeometry g;
  const Eigen::Vector2d centre(90.0, -1.75);
  std::vector<int> kinds;
  std::vector<LocalizationPath> paths =
      test_scene::firstOrderPaths(g, centre, 0.0, kClockError, true, &kinds, nullptr);
  const size_t num_first = paths.size();
  // Synthetic second-order path with two horizontal bounces (ground, then a canopy at 8 m):
  // its elevations and its length cannot belong to a single bounce at h_v.
  LocalizationPath two_horizontal;
  ASSERT_TRUE(test_scene::secondOrderPath(g, centre, 0.0, 0, kPlaneGround, kPlaneCanopy,
                                          kClockError, &two_horizontal));
  paths.push_back(two_horizontal);
  // A ghost: the LOS angles with a delay 60 ns (18 m) too long (a merged / mis-estimated path).
  // The z equation sees a length error dR as |N| = |[phi]_3| dR, here about 0.09 dR.
  size_t los_index = 0;
  while (kinds[los_index] != kLos) ++los_index;
  LocalizationPath ghost = paths[los_index];
  ghost.delay_rx_s += 60e-9;
  paths.push_back(ghost);
  // A z-consistent second-order path (ground, then wall): the height rule keeps it (only the
  // WLS residual can reject it; see WlsLocalizer_test).
  LocalizationPath wall_ground;
  ASSERT_TRUE(test_scene::secondOrderPath(g, centre, 0.0, 0, kPlaneGround, kPlaneNorth, kClockError,
                                          &wall_ground));
  paths.push_back(wall_ground);

  for (HeightRule rule : {HeightRule::kConsistency, HeightRule::kPaper}) {
    PathSelectionOptions o;
    o.height_rule = rule;
    const PathSelection sel = selectPaths(global(paths, 0.0, g), kCTOff, g, o);
    ASSERT_TRUE(sel.height_rule_applied);
    ASSERT_EQ(sel.decisions.size(), paths.size());
    for (size_t i = 0; i < num_first; ++i) {
      EXPECT_EQ(sel.decisions[i].reason, PathRejection::kSelected)
          << toString(rule) << " kind " << kinds[i];
    }
    if (rule == HeightRule::kConsistency) {
      EXPECT_EQ(sel.decisions[num_first].reason, PathRejection::kHeightRule);
      EXPECT_GT(sel.decisions[num_first].height.residual_m, 5.0);
      EXPECT_EQ(sel.decisions[num_first + 1].reason, PathRejection::kHeightRule);
      EXPECT_EQ(sel.decisions[num_first + 2].reason, PathRejection::kSelected);
      EXPECT_EQ(sel.selected.size(), num_first + 1);
    } else {
      // The literal rule cannot see either inconsistency (D = 0: pseudo point R/2 > [r_B]_3).
      EXPECT_EQ(sel.decisions[num_first].reason, PathRejection::kSelected);
      EXPECT_EQ(sel.decisions[num_first + 1].reason, PathRejection::kSelected);
    }
  }
}

TEST(PathSelection, PaperRuleDiscardsCloseGroundBounce) {
  // Vehicle close to the BS: the ground bounce is d = h_v R / ([r_B]_3 + h_v) < [r_B]_3 away.
  const LocalizationGeometry g;
  const Eigen::Vector2d centre(120.0, -9.0);
  std::vector<int> kinds;
  std::vector<double> d_true;
  const std::vector<GlobalPath> gp = global(
      test_scene::firstOrderPaths(g, centre, 0.0, kClockError, false, &kinds, &d_true), 0.0, g);
  PathSelectionOptions o;
  o.height_rule = HeightRule::kPaper;
  const PathSelection sel = selectPaths(gp, kCTOff, g, o);
  int rejected = 0;
  for (size_t i = 0; i < gp.size(); ++i) {
    if (kinds[i] == kGround && d_true[i] <= g.bsHeight_m()) {
      EXPECT_EQ(sel.decisions[i].reason, PathRejection::kHeightRule);
      ++rejected;
    } else {
      EXPECT_EQ(sel.decisions[i].reason, PathRejection::kSelected);
    }
  }
  EXPECT_GT(rejected, 0);
}

TEST(PathSelection, WrongClockOffsetRejectsLos) {
  // Why the offset must follow the clock drift: 30 m off and LOS paths fail the z equation.
  const LocalizationGeometry g;
  std::vector<int> kinds;
  const std::vector<GlobalPath> gp =
      global(test_scene::firstOrderPaths(g, Eigen::Vector2d(90, -1.75), 0.0, kClockError, true,
                                         &kinds, nullptr),
             0.0, g);
  const PathSelection sel = selectPaths(gp, kCTOff + 30.0, g, PathSelectionOptions{});
  for (size_t i = 0; i < gp.size(); ++i)
    if (kinds[i] == kLos) {
      EXPECT_EQ(sel.decisions[i].reason, PathRejection::kHeightRule);
    }
  // A non-finite offset skips the height rule (initial access).
  const PathSelection none = selectPaths(gp, std::nan(""), g, PathSelectionOptions{});
  EXPECT_FALSE(none.height_rule_applied);
  EXPECT_EQ(none.selected.size(), gp.size());
}

TEST(PathSelection, GainThresholds) {
  const LocalizationGeometry g;
  std::vector<GlobalPath> gp =
      global(test_scene::firstOrderPaths(g, Eigen::Vector2d(90, -1.75), 0.0, kClockError, true,
                                         nullptr, nullptr),
             0.0, g);
  ASSERT_GE(gp.size(), 3u);
  gp[0].gain_abs = 1e-3;
  gp[0].gain_db = gainDb(1e-3);
  gp[1].gain_abs = 1e-6;  // 60 dB below
  gp[1].gain_db = gainDb(1e-6);
  for (size_t i = 2; i < gp.size(); ++i) {
    gp[i].gain_abs = 1e-4;
    gp[i].gain_db = gainDb(1e-4);
  }
  PathSelectionOptions o;
  o.height_rule = HeightRule::kOff;
  o.min_gain_abs = 1e-6;  // |alpha| <= |alpha_th| is discarded
  PathSelection sel = selectPaths(gp, kCTOff, g, o);
  EXPECT_EQ(sel.decisions[0].reason, PathRejection::kSelected);
  EXPECT_EQ(sel.decisions[1].reason, PathRejection::kBelowGainThreshold);
  o.min_gain_abs = 0.0;
  o.max_below_strongest_db = 30.0;
  sel = selectPaths(gp, kCTOff, g, o);
  EXPECT_EQ(sel.decisions[1].reason, PathRejection::kBelowStrongest);
  EXPECT_EQ(sel.selected.size(), gp.size() - 1);
}

TEST(PathSelection, OptionsValidation) {
  PathSelectionOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.height_tolerance_m = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("height_tolerance_m"), std::string::npos);
  o = PathSelectionOptions{};
  o.max_below_strongest_db = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(PathSelection, AdapterFromChannelEstimate) {
  ArrayChannelEstimate est;
  est.status = FMompStatus::kOk;
  est.paths.resize(3);
  est.paths[0].gain = {3e-5, -4e-5};
  est.paths[0].delay_rx_s = 91.5e-9;
  est.paths[0].aoa_local = {0.3, 0.1};
  est.paths[0].aod_local = {-0.2, -0.15};
  est.paths[0].detected = true;
  est.paths[1] = est.paths[0];
  est.paths[1].detected = false;
  est.paths[2] = est.paths[0];
  est.paths[2].gain = {0.0, 0.0};
  est.paths[2].detected = true;
  const std::vector<LocalizationPath> lp = localizationPathsFromEstimate(est, 2);
  ASSERT_EQ(lp.size(), 1u);
  EXPECT_DOUBLE_EQ(lp[0].gain_abs, 5e-5);
  EXPECT_DOUBLE_EQ(lp[0].delay_rx_s, 91.5e-9);
  EXPECT_DOUBLE_EQ(lp[0].aoa_array_local.az_rad, 0.3);
  EXPECT_DOUBLE_EQ(lp[0].aod_bs_local.el_rad, -0.15);
  EXPECT_EQ(lp[0].array, 2);
  EXPECT_EQ(localizationPathsFromEstimate(est, 2, false).size(), 2u);
  est.status = FMompStatus::kNoMeasurements;
  EXPECT_TRUE(localizationPathsFromEstimate(est, 2).empty());
  std::vector<ArrayChannelEstimate> all(4, est);
  all[1].status = FMompStatus::kOk;
  all[3].status = FMompStatus::kOk;
  const std::vector<LocalizationPath> fused = localizationPathsFromEstimates(all);
  ASSERT_EQ(fused.size(), 2u);
  EXPECT_EQ(fused[0].array, 1);
  EXPECT_EQ(fused[1].array, 3);
}

}  // namespace
}  // namespace canyon::tracker
