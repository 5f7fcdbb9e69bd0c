// The inputs of VO-ChAT / VP-ChAT: window shapes, the array choice, masking, the vehicle-frame
// AoA, orientation / clock compensation, the position sequence and the stored-Z WLS adapter.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <stdexcept>

#include "tracker/localization/PathSelection.h"
#include "tracker/nets/ChatInputs.h"

namespace canyon::tracker::nets {
namespace {

constexpr int kG = 8, kN = 5;

// Z of array a at step t, row l: distinct values so that a wrong row, array or step shows.
double zValue(int t, int a, int l, int c) {
  switch (c) {
    case kZGainAbs:
      return 1e-6 * (1.0 + 0.1 * l + 0.01 * a + 0.001 * t);
    case kZDelay:
      return 60e-9 + 1e-9 * l + 0.1e-9 * t + 0.01e-9 * a;
    case kZAoaAz:
      return -0.5 + 0.2 * l + 0.01 * t + 0.001 * a;
    case kZAoaEl:
      return 0.1 - 0.02 * l;
    case kZAodAz:
      return 0.3 * l - 0.4 + 0.003 * t;
    default:
      return -0.2 + 0.01 * l + 0.001 * a;
  }
}

ChatStep makeStep(int t, int selected) {
  ChatStep s;
  s.selected_array = selected;
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    ZMatrix z(kN, kZColumns);
    for (int l = 0; l < kN; ++l)
      for (int c = 0; c < kZColumns; ++c) z(l, c) = zValue(t, a, l, c);
    s.z[a] = z;
    s.detected[a].assign(kN, 1);
  }
  s.heading_rad = 0.01 * t;
  s.fix_m = Eigen::Vector2d(100.0 + t, -1.75);
  s.clock_error_s = 5e-9 + 1e-12 * t;
  s.position_m = Eigen::Vector2d(100.0 + t + 0.5, -1.7);
  return s;
}

ChatInputs filled(int selected_last) {
  ChatInputs in;
  for (int t = 0; t < kG; ++t) in.push(makeStep(t, t == kG - 1 ? selected_last : t % 4));
  return in;
}

TEST(ChatInputs, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(ChatInputsOptions{}.IsValid(&why));
  ChatInputsOptions o;
  o.history_length = 1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("history_length"), std::string::npos);
  o = {};
  o.num_paths = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("num_paths"), std::string::npos);
}

TEST(ChatInputs, NoWindowBeforeGammaSteps) {
  ChatInputs in;
  for (int t = 0; t < kG - 1; ++t) {
    in.push(makeStep(t, 0));
    EXPECT_FALSE(in.orientationWindow());
    EXPECT_FALSE(in.positionWindow());
    EXPECT_FALSE(in.headingHistory());
    EXPECT_FALSE(in.positionSequence());
  }
  in.push(makeStep(kG - 1, 0));
  EXPECT_TRUE(in.full());
  EXPECT_TRUE(in.orientationWindow());
  EXPECT_TRUE(in.positionWindow());
  // Only Gamma steps are kept.
  in.push(makeStep(kG, 0));
  EXPECT_EQ(in.size(), kG);
  EXPECT_DOUBLE_EQ(in.at(0).heading_rad, 0.01);
}

// The heading a path implies if it were LOS, as VO-ChAT sees it (saturated).
double impliedHeading(double aoa_local_az, double yaw, double aod_local_az) {
  const double bs_boresight = radio::BsArray{}.boresight_az_world_rad;
  const double delta =
      std::remainder(aod_local_az + bs_boresight + kPi - (aoa_local_az + yaw), 2.0 * kPi);
  return kImpliedHeadingScale_rad * std::tanh(delta / kImpliedHeadingScale_rad);
}

TEST(ChatInputs, OrientationWindowUsesTheLastSelectedArrayAndTheImpliedHeading) {
  for (int selected = 0; selected < radio::kNumEgoArrays; ++selected) {
    const ChatInputs in = filled(selected);
    const std::optional<ChannelWindow> w = in.orientationWindow();
    ASSERT_TRUE(w);
    ASSERT_EQ(w->z.rows(), kG * kN);
    ASSERT_EQ(w->z.cols(), 6);
    ASSERT_EQ(w->valid.rows(), kG);
    ASSERT_EQ(w->valid.cols(), kN);
    const double yaw = radio::EgoArrayLayout{}.arrays[selected].boresight_yaw_vehicle_rad;
    for (int t = 0; t < kG; ++t) {
      for (int l = 0; l < kN; ++l) {
        EXPECT_EQ(w->valid(t, l), 1);
        // Every step shows the array selected at the LAST step (not the one of its own step);
        // the AoA column is the saturated LOS-implied heading, the others are Z-underbar's.
        EXPECT_LE(std::abs(w->z(t * kN + l, kZAoaAz)), kImpliedHeadingScale_rad);
        for (int c = 0; c < 6; ++c) {
          const double expected = c == kZAoaAz
                                      ? impliedHeading(zValue(t, selected, l, kZAoaAz), yaw,
                                                       zValue(t, selected, l, kZAodAz))
                                      : zValue(t, selected, l, c);
          EXPECT_DOUBLE_EQ(w->z(t * kN + l, c), expected) << t << " " << l << " " << c;
        }
      }
    }
  }
}

// A LOS path seen by any of the four arrays implies the vehicle's heading (saturated),
// whatever the geometry.
TEST(ChatInputs, LosPathImpliesTheHeadingForEveryArray) {
  const radio::BsArray bs;
  const radio::EgoArrayLayout ego;
  const double heading = 0.3 * kPi / 180.0;
  const Eigen::Vector2d centre(90.0, -1.75);
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    const Eigen::Vector3d d = bs.position_world_m - ego.worldPosition(a, centre, heading);
    const double aoa_local = std::remainder(
        std::atan2(d.y(), d.x()) - heading - ego.arrays[a].boresight_yaw_vehicle_rad, 2.0 * kPi);
    const double aod_local =
        std::remainder(std::atan2(-d.y(), -d.x()) - bs.boresight_az_world_rad, 2.0 * kPi);
    ChatInputs in;
    for (int t = 0; t < kG; ++t) {
      ChatStep s = makeStep(t, a);
      s.z[a](0, kZAoaAz) = aoa_local;
      s.z[a](0, kZAodAz) = aod_local;
      in.push(s);
    }
    const double seen = in.orientationWindow()->z((kG - 1) * kN, kZAoaAz);
    const double c = kImpliedHeadingScale_rad;
    EXPECT_NEAR(seen, c * std::tanh(heading / c), 1e-12) << "array " << a;
  }
}

TEST(ChatInputs, UndetectedMissingAndNonFiniteRowsAreMaskedAndZeroed) {
  ChatInputs in;
  for (int t = 0; t < kG; ++t) {
    ChatStep s = makeStep(t, 1);
    if (t == 2) s.detected[1][3] = 0;
    if (t == 3) s.z[1].conservativeResize(3, kZColumns);  // two rows missing
    if (t == 4) s.z[1](0, kZAoaEl) = std::nan("");
    if (t == 5) s.detected[1].resize(2);  // flags shorter than Z
    in.push(s);
  }
  const std::optional<ChannelWindow> w = in.orientationWindow();
  ASSERT_TRUE(w);
  const auto masked = [&](int t, int l) {
    return w->valid(t, l) == 0 && w->z.row(t * kN + l).isZero();
  };
  EXPECT_TRUE(masked(2, 3));
  EXPECT_TRUE(masked(3, 3));
  EXPECT_TRUE(masked(3, 4));
  EXPECT_TRUE(masked(4, 0));
  EXPECT_TRUE(masked(5, 2) && masked(5, 3) && masked(5, 4));
  EXPECT_EQ(w->valid(5, 1), 1);
  EXPECT_EQ(w->valid.cast<int>().sum(), kG * kN - 7);
}

TEST(ChatInputs, NoWindowWithoutASelectedArrayOrAPathAtTheLastStep) {
  EXPECT_FALSE(filled(-1).orientationWindow());
  EXPECT_FALSE(filled(-1).positionWindow());
  ChatInputs in;
  for (int t = 0; t < kG; ++t) {
    ChatStep s = makeStep(t, 0);
    if (t == kG - 1) s.detected[0].assign(kN, 0);
    in.push(s);
  }
  EXPECT_FALSE(in.orientationWindow());
  // A path-less EARLIER step is fine (masked).
  ChatInputs early;
  for (int t = 0; t < kG; ++t) {
    ChatStep s = makeStep(t, 0);
    if (t == 0) s.z[0].resize(0, kZColumns);
    early.push(s);
  }
  ASSERT_TRUE(early.orientationWindow());
  EXPECT_EQ(early.orientationWindow()->valid.row(0).cast<int>().sum(), 0);
}

TEST(ChatInputs, PositionWindowCompensatesHeadingAndClockPerStep) {
  ChatInputs in;
  for (int t = 0; t < kG; ++t) {
    ChatStep s = makeStep(t, 3);
    if (t == 2 || t == 3) s.clock_error_s = std::nan("");  // no fix: borrow the next estimate
    in.push(s);
  }
  const std::optional<ChannelWindow> vo = in.orientationWindow();
  const std::optional<ChannelWindow> vp = in.positionWindow();
  ASSERT_TRUE(vo && vp);
  for (int t = 0; t < kG; ++t) {
    const double heading = 0.01 * t;
    const int clock_step = (t == 2 || t == 3) ? 4 : t;
    const double e = 5e-9 + 1e-12 * clock_step;
    for (int l = 0; l < kN; ++l) {
      const int r = t * kN + l;
      const double yaw = radio::EgoArrayLayout{}.arrays[3].boresight_yaw_vehicle_rad;
      EXPECT_DOUBLE_EQ(vp->z(r, kZAoaAz), zValue(t, 3, l, kZAoaAz) + yaw + heading);  // global
      EXPECT_NEAR(vp->z(r, kZDelay), vo->z(r, kZDelay) - e, 1e-20);  // absolute ToA
      for (int c : {kZGainAbs, kZAoaEl, kZAodAz, kZAodEl})
        EXPECT_DOUBLE_EQ(vp->z(r, c), vo->z(r, c));
    }
  }
  EXPECT_EQ(vp->valid, vo->valid);
}

TEST(ChatInputs, PositionWindowClockFillAfterTheNewestEstimateAndMissingHeading) {
  ChatInputs in;
  for (int t = 0; t < kG; ++t) {
    ChatStep s = makeStep(t, 0);
    if (t >= kG - 2) s.clock_error_s = std::nan("");  // the newest estimate is step 5
    in.push(s);
  }
  const std::optional<ChannelWindow> vp = in.positionWindow();
  ASSERT_TRUE(vp);
  const double e5 = 5e-9 + 5e-12;
  EXPECT_NEAR(vp->z((kG - 1) * kN, kZDelay), zValue(kG - 1, 0, 0, kZDelay) - e5, 1e-20);
  in.latest().heading_rad = std::nan("");
  EXPECT_FALSE(in.positionWindow());
  EXPECT_TRUE(in.orientationWindow());  // VO-ChAT does not need the heading
  ChatInputs none;
  for (int t = 0; t < kG; ++t) {
    ChatStep s = makeStep(t, 0);
    s.clock_error_s = std::nan("");
    none.push(s);
  }
  EXPECT_FALSE(none.positionWindow());
}

TEST(ChatInputs, HistoriesAndPositionSequence) {
  ChatInputs in = filled(0);
  const std::optional<Eigen::VectorXd> h = in.headingHistory();
  ASSERT_TRUE(h);
  ASSERT_EQ(h->size(), kG - 1);
  for (int t = 0; t < kG - 1; ++t) EXPECT_DOUBLE_EQ((*h)[t], 0.01 * t);
  const std::optional<Eigen::MatrixXd> r = in.positionSequence();
  ASSERT_TRUE(r);
  ASSERT_EQ(r->rows(), kG);
  ASSERT_EQ(r->cols(), 2);
  // Entries relative to the current fix (100 + Gamma - 1, -1.75); the fix itself is 0.
  for (int t = 0; t < kG - 1; ++t) {
    EXPECT_DOUBLE_EQ((*r)(t, 0), (100.0 + t + 0.5) - (100.0 + kG - 1));
    EXPECT_DOUBLE_EQ((*r)(t, 1), -1.7 - (-1.75));
  }
  EXPECT_DOUBLE_EQ((*r)(kG - 1, 0), 0.0);
  EXPECT_DOUBLE_EQ((*r)(kG - 1, 1), 0.0);
  in.latest().fix_m.reset();
  EXPECT_FALSE(in.positionSequence());
  ChatInputs hole;
  for (int t = 0; t < kG; ++t) {
    ChatStep s = makeStep(t, 0);
    if (t == 1) {
      s.position_m.reset();
      s.heading_rad = std::nan("");
    }
    hole.push(s);
  }
  EXPECT_FALSE(hole.positionSequence());
  EXPECT_FALSE(hole.headingHistory());
}

TEST(ChatInputs, FixGateAgainstTheExtrapolatedEntries) {
  ChatInputs in = filled(0);
  // Entries r_t = (100.5 + t, -1.7): the extrapolation to the newest step is (107.5, -1.7).
  ASSERT_TRUE(in.extrapolatedPosition());
  EXPECT_TRUE(in.extrapolatedPosition()->isApprox(Eigen::Vector2d(107.5, -1.7)));
  EXPECT_FALSE(in.fixOutsideGate());  // the fix (107, -1.75) is 0.5 m away
  in.latest().fix_m = Eigen::Vector2d(107.5, -1.7 + 3.1);
  EXPECT_TRUE(in.fixOutsideGate());
  EXPECT_FALSE(in.positionSequence());  // no VP-ChAT input for an outlier fix
  in.latest().fix_m = Eigen::Vector2d(107.5, -1.7 + 2.9);
  EXPECT_FALSE(in.fixOutsideGate());
  EXPECT_TRUE(in.positionSequence());
  in.clearPositionEntries();
  EXPECT_FALSE(in.extrapolatedPosition());
  EXPECT_FALSE(in.fixOutsideGate());  // nothing to compare with
  EXPECT_TRUE(in.latest().position_m);
  ChatInputsOptions bad;
  bad.vp_fix_gate_m = 0.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("vp_fix_gate_m"), std::string::npos);
}

TEST(ChatInputs, RejectsTooManyPathsAndBadArrays) {
  ChatInputs in;
  ChatStep s = makeStep(0, 0);
  s.z[2] = ZMatrix::Zero(kN + 1, kZColumns);
  EXPECT_THROW(in.push(s), std::invalid_argument);
  ChatStep bad = makeStep(0, 4);
  EXPECT_THROW(in.push(bad), std::invalid_argument);
  EXPECT_EQ(in.size(), 0);
}

// F-MOMP's output for one array as ArrayTracker fills it (z rows from the paths).
ArrayChannelEstimate estimateOf(int t, int a, FMompStatus status) {
  ArrayChannelEstimate e;
  e.status = status;
  e.z.resize(kN, kZColumns);
  for (int l = 0; l < kN; ++l) {
    PathEstimate p;
    p.gain = std::polar(zValue(t, a, l, kZGainAbs), 0.3 * l);
    p.delay_rx_s = zValue(t, a, l, kZDelay);
    p.aoa_local = {zValue(t, a, l, kZAoaAz), zValue(t, a, l, kZAoaEl)};
    p.aod_local = {zValue(t, a, l, kZAodAz), zValue(t, a, l, kZAodEl)};
    p.detected = l < 3;
    e.paths.push_back(p);
    e.z.row(l) << std::abs(p.gain), p.delay_rx_s, p.aoa_local.az_rad, p.aoa_local.el_rad,
        p.aod_local.az_rad, p.aod_local.el_rad;
  }
  e.num_detected = 3;
  return e;
}

TEST(ChatInputs, StepFromEstimatesAndStoredZGiveTheLoopsLocalizationPaths) {
  std::vector<ArrayChannelEstimate> estimates;
  for (int a = 0; a < radio::kNumEgoArrays; ++a)
    estimates.push_back(estimateOf(0, a, a == 3 ? FMompStatus::kNoMeasurements : FMompStatus::kOk));
  const ChatStep s = chatStepFromEstimates(estimates, 1);
  EXPECT_EQ(s.selected_array, 1);
  EXPECT_EQ(s.detected[0], (std::vector<std::uint8_t>{1, 1, 1, 0, 0}));
  EXPECT_EQ(s.detected[3], std::vector<std::uint8_t>(kN, 0));  // not measured: nothing usable
  EXPECT_TRUE(s.z[2].isApprox(estimates[2].z));
  const std::vector<LocalizationPath> loop = localizationPathsFromEstimates(estimates);
  const std::vector<LocalizationPath> replay = localizationPathsFromStep(s);
  ASSERT_EQ(loop.size(), replay.size());
  ASSERT_EQ(loop.size(), 9u);
  for (std::size_t i = 0; i < loop.size(); ++i) {
    EXPECT_EQ(loop[i].array, replay[i].array);
    EXPECT_DOUBLE_EQ(loop[i].gain_abs, replay[i].gain_abs);
    EXPECT_DOUBLE_EQ(loop[i].delay_rx_s, replay[i].delay_rx_s);
    EXPECT_DOUBLE_EQ(loop[i].aoa_array_local.az_rad, replay[i].aoa_array_local.az_rad);
    EXPECT_DOUBLE_EQ(loop[i].aoa_array_local.el_rad, replay[i].aoa_array_local.el_rad);
    EXPECT_DOUBLE_EQ(loop[i].aod_bs_local.az_rad, replay[i].aod_bs_local.az_rad);
    EXPECT_DOUBLE_EQ(loop[i].aod_bs_local.el_rad, replay[i].aod_bs_local.el_rad);
  }
}

TEST(ChatInputs, AppendWindowIsSampleMajorRowMajor) {
  const ChatInputs in = filled(0);
  const ChannelWindow w = *in.orientationWindow();
  std::vector<float> channels;
  std::vector<std::uint8_t> valid;
  appendWindow(w, &channels, &valid);
  appendWindow(w, &channels, &valid);
  ASSERT_EQ(channels.size(), 2u * kG * kN * 6);
  ASSERT_EQ(valid.size(), 2u * kG * kN);
  // Sample 1, step 3, path 2, column kZAoaAz.
  const std::size_t i = static_cast<std::size_t>(kG * kN * 6 + (3 * kN + 2) * 6 + kZAoaAz);
  EXPECT_FLOAT_EQ(channels[i], static_cast<float>(w.z(3 * kN + 2, kZAoaAz)));
}

}  // namespace
}  // namespace canyon::tracker::nets
