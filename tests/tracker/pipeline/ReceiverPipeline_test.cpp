// The receiver pipeline on exact first-order paths of the shared localisation scene: the fix is
// the true position whenever the compensation heading is the true one, the road direction is
// the prior everywhere the pipeline needs one, and the options are checked.
#include "tracker/pipeline/ReceiverPipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "tests/tracker/LocalizationTestScene.h"

namespace canyon::tracker {
namespace {

using test_scene::firstOrderPaths;

constexpr double kDt = 0.01, kSpeed = 16.7;

// F-MOMP's output as the pipeline reads it: one Z row per path, every row detected.
nets::ChatStep channelsOf(const std::vector<LocalizationPath>& paths) {
  nets::ChatStep s;
  std::array<int, radio::kNumEgoArrays> rows{};
  for (const LocalizationPath& p : paths) ++rows[static_cast<std::size_t>(p.array)];
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    s.z[a].resize(rows[a], kZColumns);
    s.detected[a].assign(static_cast<std::size_t>(rows[a]), 1);
    rows[a] = 0;
  }
  for (const LocalizationPath& p : paths) {
    const int a = p.array, l = rows[static_cast<std::size_t>(a)]++;
    s.z[a](l, kZGainAbs) = p.gain_abs;
    s.z[a](l, kZDelay) = p.delay_rx_s;
    s.z[a](l, kZAoaAz) = p.aoa_array_local.az_rad;
    s.z[a](l, kZAoaEl) = p.aoa_array_local.el_rad;
    s.z[a](l, kZAodAz) = p.aod_bs_local.az_rad;
    s.z[a](l, kZAodEl) = p.aod_bs_local.el_rad;
  }
  s.selected_array = 0;
  return s;
}

// A car driving straight at `heading` along the scene's road, clock error 12 ns.
ReceiverInput inputAt(int k, double heading, const OrientationInput& orientation) {
  const LocalizationGeometry g;
  const double t = k * kDt;
  const Eigen::Vector2d centre = Eigen::Vector2d(60.0, -1.75) +
                                 kSpeed * t * Eigen::Vector2d(std::cos(heading), std::sin(heading));
  ReceiverInput in;
  in.time_s = t;
  in.channels = channelsOf(firstOrderPaths(g, centre, heading, 12e-9, true, nullptr, nullptr));
  in.orientation = orientation;
  in.odometry.speed_mps = kSpeed;
  in.odometry.yaw_rate_radps = 0.0;
  return in;
}

Eigen::Vector2d truthAt(int k, double heading) {
  return Eigen::Vector2d(60.0, -1.75) +
         kSpeed * k * kDt * Eigen::Vector2d(std::cos(heading), std::sin(heading));
}

TEST(ReceiverPipeline, TrueHeadingGivesTheTrueFixAndTheFiltersFollow) {
  const double heading = 0.05;
  ReceiverPipeline pipeline(LocalizationGeometry{}, ReceiverPipelineOptions{});
  for (int k = 0; k < 60; ++k) {
    const ReceiverOutput& r =
        pipeline.step(inputAt(k, heading, OrientationInput::trueOrientationForEvaluation(heading)));
    ASSERT_TRUE(r.wls_ok) << "step " << k << ": " << r.wls_reason;
    EXPECT_LT((r.wls_m - truthAt(k, heading)).norm(), 1e-6) << "step " << k;
    EXPECT_NEAR(r.clock_error_s, 12e-9, 1e-14);
    EXPECT_DOUBLE_EQ(r.compensation_heading_rad, heading);
    EXPECT_GT(r.detected_paths, 4);
    // Both filters start at the first fix whose clock is confirmed.
    EXPECT_EQ(r.ekf_valid, k >= SingleShotOptions{}.clock_confirm_fixes) << "step " << k;
    EXPECT_EQ(r.ukf_valid, k >= SingleShotOptions{}.clock_confirm_fixes) << "step " << k;
    EXPECT_FALSE(r.vochat_valid);  // no nets
    EXPECT_FALSE(r.vpchat_valid);
  }
  // Exact fixes: both filters end within centimetres of the truth.
  const ReceiverOutput& last =
      pipeline.step(inputAt(60, heading, OrientationInput::trueOrientationForEvaluation(heading)));
  EXPECT_LT((last.ekf_m - truthAt(60, heading)).norm(), 0.05);
  EXPECT_LT((last.ukf_m - truthAt(60, heading)).norm(), 0.05);
}

TEST(ReceiverPipeline, WithoutCompensationTheRoadDirectionIsTheHeadingAssumed) {
  // The car drives along a road at 0.3 rad. Without compensation the WLS assumes the road's
  // direction: exact when the pipeline knows the road, off by metres when it assumes +x.
  const double road = 0.3;
  ReceiverPipelineOptions knows;
  knows.road_direction_rad = road;
  ReceiverPipeline right(LocalizationGeometry{}, knows);
  ReceiverPipeline wrong(LocalizationGeometry{}, ReceiverPipelineOptions{});
  for (int k = 0; k < 5; ++k) {
    const ReceiverInput in = inputAt(k, road, OrientationInput::none());
    const ReceiverOutput& r = right.step(in);
    ASSERT_TRUE(r.wls_ok) << r.wls_reason;
    EXPECT_TRUE(std::isnan(r.compensation_heading_rad));
    EXPECT_LT((r.wls_m - truthAt(k, road)).norm(), 1e-6);
    const ReceiverOutput& w = wrong.step(in);
    EXPECT_TRUE(!w.wls_ok || (w.wls_m - truthAt(k, road)).norm() > 0.5);
  }
  // The EKF starts from the road direction (its first fix sets the position only; no VO-ChAT,
  // no heading update), at the first fix whose clock is confirmed.
  ReceiverPipeline fresh(LocalizationGeometry{}, knows);
  const int start = SingleShotOptions{}.clock_confirm_fixes;
  for (int k = 0; k < start; ++k)
    EXPECT_FALSE(fresh.step(inputAt(k, road, OrientationInput::none())).ekf_valid);
  const ReceiverOutput& first = fresh.step(inputAt(start, road, OrientationInput::none()));
  ASSERT_TRUE(first.ekf_valid);
  EXPECT_DOUBLE_EQ(first.ekf_heading_rad, road);
}

TEST(ReceiverPipeline, TheRoadPriorIsReadAtTheReceiversOwnEstimates) {
  // The map's road direction is a function of position; the pipeline reads it at the route's
  // start before its first estimate, then at its own last estimate (the fused pose, else the
  // WLS fix) and, to start the EKF, the UKF and the fused pose, at the fix that starts them.
  const double road = 0.3;
  std::vector<Eigen::Vector2d> queries;
  ReceiverPipelineOptions o;
  o.road_start_m = Eigen::Vector2d(40.0, -1.75);
  o.road_heading_at = [&](const Eigen::Vector2d& p) {
    queries.push_back(p);
    return road;
  };
  ReceiverPipeline pipeline(LocalizationGeometry{}, o);
  const int start = SingleShotOptions{}.clock_confirm_fixes;
  Eigen::Vector2d previous = o.road_start_m;
  for (int k = 0; k <= start; ++k) {
    const std::size_t before = queries.size();
    const ReceiverOutput& r = pipeline.step(inputAt(k, road, OrientationInput::none()));
    ASSERT_TRUE(r.wls_ok) << r.wls_reason;
    ASSERT_GT(queries.size(), before) << "step " << k;
    EXPECT_EQ(queries[before], previous) << "step " << k;  // orientation = none's heading
    EXPECT_LT((r.wls_m - truthAt(k, road)).norm(), 1e-6) << "step " << k;
    // Only the receiver's own positions are queried.
    for (std::size_t i = before; i < queries.size(); ++i)
      EXPECT_TRUE(queries[i] == previous || queries[i] == r.wls_m) << "step " << k;
    if (r.ekf_valid) {
      EXPECT_EQ(k, start);
      EXPECT_DOUBLE_EQ(r.ekf_heading_rad, road);
      bool read_at_fix = false;
      for (std::size_t i = before + 1; i < queries.size(); ++i)
        read_at_fix |= queries[i] == r.wls_m;
      EXPECT_TRUE(read_at_fix) << "the EKF's heading is read at its starting fix";
    }
    previous = r.fused_valid ? r.fused_m : r.wls_m;
  }
  // A road whose direction changes along it: the prior read at the start (+x) is wrong for a
  // car driving at 0.3 rad, so without compensation the first fix is off.
  ReceiverPipelineOptions bent;
  bent.road_start_m = Eigen::Vector2d(0.0, 0.0);
  bent.road_heading_at = [&](const Eigen::Vector2d& p) { return p.x() < 50.0 ? 0.0 : road; };
  ReceiverPipeline off(LocalizationGeometry{}, bent);
  const ReceiverOutput& r0 = off.step(inputAt(0, road, OrientationInput::none()));
  EXPECT_TRUE(!r0.wls_ok || (r0.wls_m - truthAt(0, road)).norm() > 0.5);
}

TEST(ReceiverPipeline, ResetForgetsTheTrajectory) {
  ReceiverPipeline pipeline(LocalizationGeometry{}, ReceiverPipelineOptions{});
  std::vector<Eigen::Vector2d> first;
  for (int k = 0; k < 10; ++k)
    first.push_back(
        pipeline.step(inputAt(k, 0.0, OrientationInput::trueOrientationForEvaluation(0.0))).ekf_m);
  pipeline.reset();
  for (int k = 0; k < 10; ++k)
    EXPECT_EQ(
        pipeline.step(inputAt(k, 0.0, OrientationInput::trueOrientationForEvaluation(0.0))).ekf_m,
        first[static_cast<std::size_t>(k)]);
}

TEST(ReceiverPipeline, UkfOffGivesNoUkfEstimate) {
  ReceiverPipelineOptions o;
  o.ukf = false;
  ReceiverPipeline pipeline(LocalizationGeometry{}, o);
  for (int k = 0; k < 10; ++k) {
    const ReceiverOutput& r =
        pipeline.step(inputAt(k, 0.0, OrientationInput::trueOrientationForEvaluation(0.0)));
    EXPECT_TRUE(r.wls_ok);
    EXPECT_FALSE(r.ukf_valid);
  }
}

// The paper-setup run s1_start_x_m80.0: its initial access took a reflection for the LOS, the
// first fixes were 20-30 m off with clocks that jumped, and the UKF, started at the first of
// them with a 1 m prior, gated out every path after it and stayed 21 m off for the whole run.
// Here the first 3 steps' paths are those of a place 20 m behind with a jumping clock; the UKF
// must wait for a confirmed clock and then track the truth.
TEST(ReceiverPipeline, TheUkfDoesNotStartAtAnUnconfirmedInitialAccessFix) {
  const double heading = 0.0;
  const LocalizationGeometry g;
  const OrientationInput orientation = OrientationInput::trueOrientationForEvaluation(heading);
  ReceiverPipeline pipeline(g, ReceiverPipelineOptions{});
  for (int k = 0; k < 3; ++k) {
    ReceiverInput in = inputAt(k, heading, orientation);
    in.channels = channelsOf(firstOrderPaths(g, truthAt(k, heading) - Eigen::Vector2d(20.0, 0.0),
                                             heading, 12e-9 + 30e-9 * k, true, nullptr, nullptr));
    const ReceiverOutput& r = pipeline.step(in);
    ASSERT_TRUE(r.wls_ok) << r.wls_reason;
    EXPECT_GT((r.wls_m - truthAt(k, heading)).norm(), 15.0);
    EXPECT_FALSE(r.ukf_valid) << "step " << k;
  }
  bool started = false;
  for (int k = 3; k <= 80; ++k) {
    const ReceiverOutput& r = pipeline.step(inputAt(k, heading, orientation));
    ASSERT_TRUE(r.wls_ok) << "step " << k << ": " << r.wls_reason;
    started = started || r.ukf_valid;
    if (k == 80) {
      ASSERT_TRUE(r.ukf_valid);
      EXPECT_LT((r.ukf_m - truthAt(k, heading)).norm(), 0.05);
      EXPECT_LT((r.ekf_m - truthAt(k, heading)).norm(), 0.05);
    }
  }
  EXPECT_TRUE(started);
}

TEST(ReceiverPipeline, FusedEstimatesTheHeadingTheWlsWasNotGiven) {
  // The car drives at 0.05 rad; the WLS assumes the road (+x, no compensation) and is off. The
  // fused stage starts there with the road's heading and finds the true pose from the paths.
  const double heading = 0.05;
  ReceiverPipeline pipeline(LocalizationGeometry{}, ReceiverPipelineOptions{});
  for (int k = 0; k < 20; ++k) {
    const ReceiverOutput& r = pipeline.step(inputAt(k, heading, OrientationInput::none()));
    ASSERT_TRUE(r.fused_valid) << "step " << k << ": " << r.fused_reason;
    EXPECT_LT((r.fused_m - truthAt(k, heading)).norm(), 1e-6) << "step " << k;
    EXPECT_NEAR(r.fused_heading_rad, heading, 1e-8) << "step " << k;
    EXPECT_GT(r.fused_position_sd_m, 0.0);
    EXPECT_LT(r.fused_heading_sd_rad, degToRad(0.5));
    if (k == 0) {
      EXPECT_GT((r.wls_m - truthAt(k, heading)).norm(), 0.1);
    }
  }
}

TEST(ReceiverPipeline, FusedOffGivesNoFusedEstimate) {
  ReceiverPipelineOptions o;
  o.fused = false;
  ReceiverPipeline pipeline(LocalizationGeometry{}, o);
  const ReceiverOutput& r =
      pipeline.step(inputAt(0, 0.0, OrientationInput::trueOrientationForEvaluation(0.0)));
  EXPECT_TRUE(r.wls_ok);
  EXPECT_FALSE(r.fused_valid);
}

// VP-ChAT's position sequence ends with the estimate its model was trained to correct: the WLS
// fix (the paper's) or the fused pose, with that estimate's clock error.
nets::ChatTracker chatWithFix(nets::VpChatFix fix) {
  nets::PositionNetOptions o;
  o.fix = fix;
  return nets::ChatTracker(nets::OrientationNet{}, nets::PositionNet(o), LocalizationGeometry{});
}

TEST(ReceiverPipeline, VpChatGetsTheEstimateItsModelCorrects) {
  // Heading 0.05 rad, no compensation: the WLS fix is off by the heading, the fused one is not.
  const double heading = 0.05;
  for (const nets::VpChatFix fix : {nets::VpChatFix::kWls, nets::VpChatFix::kFused}) {
    nets::ChatTracker chat = chatWithFix(fix);
    ReceiverPipeline pipeline(LocalizationGeometry{}, ReceiverPipelineOptions{}, &chat);
    const ReceiverOutput& r = pipeline.step(inputAt(0, heading, OrientationInput::none()));
    ASSERT_TRUE(r.wls_ok && r.fused_valid) << r.wls_reason << " / " << r.fused_reason;
    ASSERT_GT((r.wls_m - r.fused_m).norm(), 0.1);
    const nets::ChatStep& latest = chat.inputs().latest();
    ASSERT_TRUE(latest.fix_m.has_value()) << toString(fix);
    const bool fused = fix == nets::VpChatFix::kFused;
    EXPECT_EQ(*latest.fix_m, fused ? r.fused_m : r.wls_m) << toString(fix);
    EXPECT_EQ(latest.clock_error_s, fused ? r.fused_clock_error_s : r.clock_error_s);
    // The fused clock is the radio's 12 ns (exact paths).
    EXPECT_NEAR(r.fused_clock_error_s, 12e-9, 1e-15);
  }
}

TEST(ReceiverPipeline, AFusedVpChatModelNeedsTheFusedStage) {
  nets::ChatTracker chat = chatWithFix(nets::VpChatFix::kFused);
  ReceiverPipelineOptions o;
  o.fused = false;
  try {
    ReceiverPipeline p(LocalizationGeometry{}, o, &chat);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ReceiverPipelineOptions::fused"), std::string::npos)
        << e.what();
  }
  nets::ChatTracker wls = chatWithFix(nets::VpChatFix::kWls);
  EXPECT_NO_THROW(ReceiverPipeline(LocalizationGeometry{}, o, &wls));
}

TEST(ReceiverPipeline, BadOptionsThrowNamingTheField) {
  const auto message = [](const ReceiverPipelineOptions& o) {
    try {
      ReceiverPipeline p(LocalizationGeometry{}, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  ReceiverPipelineOptions o;
  o.road_direction_rad = std::nan("");
  EXPECT_NE(message(o).find("road_direction_rad"), std::string::npos) << message(o);
  o = ReceiverPipelineOptions{};
  o.road_start_m.y() = std::nan("");
  EXPECT_NE(message(o).find("road_start_m"), std::string::npos) << message(o);
  o = ReceiverPipelineOptions{};
  o.ukf_prior_speed_sd_mps = 0.0;
  EXPECT_NE(message(o).find("ukf_prior_speed_sd_mps"), std::string::npos) << message(o);
  o = ReceiverPipelineOptions{};
  o.ukf_options.odometer_speed_sd_mps = -1.0;
  EXPECT_NE(message(o).find("odometer_speed_sd_mps"), std::string::npos) << message(o);
  o = ReceiverPipelineOptions{};
  o.fused_restart_after_s = -1.0;
  EXPECT_NE(message(o).find("fused_restart_after_s"), std::string::npos) << message(o);
  o = ReceiverPipelineOptions{};
  o.fused_options.loss_scale = 0.0;
  EXPECT_NE(message(o).find("FusedPoseOptions::loss_scale"), std::string::npos) << message(o);
  o = ReceiverPipelineOptions{};
  o.plausible_region.min_m.x() = 10.0;
  o.plausible_region.max_m.x() = 10.0;
  EXPECT_NE(message(o).find("ReceiverPipelineOptions::plausible_region"), std::string::npos)
      << message(o);
}

// The map's region is the gate of both the WLS fix and the fused pose: a region that holds the
// road gives fixes, one beside it none (the same exact paths).
TEST(ReceiverPipeline, ThePlausibleRegionGatesTheWlsAndTheFusedPose) {
  const double heading = 0.0;
  ReceiverPipelineOptions inside, beside;
  inside.plausible_region.min_m = Eigen::Vector2d(0.0, -20.0);
  inside.plausible_region.max_m = Eigen::Vector2d(200.0, 20.0);
  beside.plausible_region.min_m = Eigen::Vector2d(0.0, 5.0);  // north of the road
  beside.plausible_region.max_m = Eigen::Vector2d(200.0, 20.0);
  ReceiverPipeline on_map(LocalizationGeometry{}, inside), off_map(LocalizationGeometry{}, beside);
  for (int k = 0; k < 5; ++k) {
    const ReceiverInput in =
        inputAt(k, heading, OrientationInput::trueOrientationForEvaluation(heading));
    const ReceiverOutput& a = on_map.step(in);
    EXPECT_TRUE(a.wls_ok) << a.wls_reason;
    EXPECT_TRUE(a.fused_valid) << a.fused_reason;
    const ReceiverOutput& b = off_map.step(in);
    EXPECT_FALSE(b.wls_ok);
    EXPECT_NE(b.wls_reason.find("plausible region"), std::string::npos) << b.wls_reason;
    EXPECT_FALSE(b.fused_valid);
  }
}

}  // namespace
}  // namespace canyon::tracker
