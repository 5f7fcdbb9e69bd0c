// ChatTracker, the nets in the loop: no output before Gamma steps, the histories are the nets'
// own outputs (or the caller's prior / the fix before), missing fixes, absent nets, model files.
// That it never needs truth is structural: its API takes estimates, a prior and static facts only
// (and tracker_includes_no_ground_truth checks that tracker/ includes no truth source).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tracker/nets/ChatTracker.h"
#include "tracker/nets/Trainer.h"

namespace canyon::tracker::nets {
namespace {

constexpr int kG = 8, kN = 5;

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("canyon_chattracker_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

ChanStaOptions small() {
  ChanStaOptions c;
  c.key_dim = 8;
  c.value_dim = 16;
  return c;
}

OrientationNet smallVo() {
  OrientationNetOptions o;
  o.chansta = small();
  o.seed = 5;
  OrientationNet net(o);
  Normalization n;
  n.z_mean << 1e-6, 60e-9, 0.0, 0.0, 0.0, 0.0;
  n.z_std << 1e-6, 10e-9, 1.0, 0.3, 1.0, 0.3;
  n.history_mean = Eigen::VectorXd::Constant(1, 0.0);
  n.history_std = Eigen::VectorXd::Constant(1, 0.05);
  net.setNormalization(n);
  return net;
}

PositionNet smallVp() {
  PositionNetOptions o;
  o.chansta = small();
  o.seed = 6;
  PositionNet net(o);
  Normalization n;
  n.z_mean << 1e-6, 60e-9, 0.0, 0.0, 0.0, 0.0;
  n.z_std << 1e-6, 10e-9, 1.0, 0.3, 1.0, 0.3;
  n.history_mean = Eigen::Vector2d(100.0, -1.75);
  n.history_std = Eigen::Vector2d(20.0, 0.5);
  n.output_mean = Eigen::Vector2d(0.0, 0.0);
  n.output_std = Eigen::Vector2d(0.5, 0.5);
  net.setNormalization(n);
  return net;
}

// F-MOMP output of step t: every array measured, 4 of 5 paths detected, angles moving.
std::vector<ArrayChannelEstimate> estimates(int t) {
  std::vector<ArrayChannelEstimate> e(radio::kNumEgoArrays);
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    e[a].status = FMompStatus::kOk;
    e[a].z.resize(kN, kZColumns);
    for (int l = 0; l < kN; ++l) {
      PathEstimate p;
      p.gain = {1e-6 * (2.0 - 0.3 * l) * (1.0 + 0.1 * a), 0.0};
      p.delay_rx_s = 55e-9 + 3e-9 * l + 0.05e-9 * t;
      p.aoa_local = {0.4 * std::sin(0.3 * t + l + a), 0.05 * l};
      p.aod_local = {0.2 * l - 0.3 + 0.002 * t, -0.1};
      p.detected = l < 4;
      e[a].paths.push_back(p);
      e[a].z.row(l) << std::abs(p.gain), p.delay_rx_s, p.aoa_local.az_rad, p.aoa_local.el_rad,
          p.aod_local.az_rad, p.aod_local.el_rad;
    }
    e[a].num_detected = 4;
  }
  return e;
}

Eigen::Vector2d fixAt(int t) {
  return Eigen::Vector2d(100.0 + 0.17 * t + 0.3 * std::sin(t), -1.75 + 0.2 * std::cos(t));
}

int selectedAt(int t) {
  return (t / 5) % 4;
}

TEST(ChatTracker, NoOutputBeforeGammaStepsThenBothNets) {
  ChatTracker chat(smallVo(), smallVp(), LocalizationGeometry{});
  EXPECT_TRUE(chat.hasOrientationNet());
  EXPECT_TRUE(chat.hasPositionNet());
  EXPECT_EQ(chat.historyLength(), kG);
  EXPECT_EQ(chat.numPaths(), kN);
  for (int t = 0; t < kG + 4; ++t) {
    chat.beginStep(estimates(t), selectedAt(t));
    const std::optional<double> h = chat.predictHeading(0.0);
    const std::optional<Eigen::Vector2d> r = chat.correctPosition(fixAt(t), 4e-9);
    EXPECT_EQ(h.has_value(), t >= kG - 1) << t;
    EXPECT_EQ(r.has_value(), t >= kG - 1) << t;
    if (h) {
      EXPECT_TRUE(std::isfinite(*h));
      EXPECT_DOUBLE_EQ(chat.currentHeading(), *h);
    } else {
      EXPECT_DOUBLE_EQ(chat.currentHeading(), 0.0);  // the prior
    }
    if (r) {
      EXPECT_TRUE(r->allFinite());
    }
  }
}

// The heading history the net reads is the prior before VO-ChAT's first output and its own
// outputs afterwards; the position sequence is the fixes before VP-ChAT's first output and its
// own corrections afterwards. Checked against the nets called directly on those histories.
TEST(ChatTracker, HistoriesAreTheNetsOwnOutputs) {
  ChatTracker chat(smallVo(), smallVp(), LocalizationGeometry{});
  const OrientationNet vo = smallVo();  // same seed: same weights
  const PositionNet vp = smallVp();
  ChatInputs mirror;
  std::vector<double> heading_entries;
  std::vector<Eigen::Vector2d> position_entries;
  const double prior = 0.02;
  int vo_outputs = 0, vp_outputs = 0;
  for (int t = 0; t < 20; ++t) {
    chat.beginStep(estimates(t), selectedAt(t));
    mirror.push(chatStepFromEstimates(estimates(t), selectedAt(t)));
    const std::optional<double> h = chat.predictHeading(prior);
    if (mirror.full()) {
      Eigen::VectorXd history(kG - 1);
      for (int i = 0; i < kG - 1; ++i) history[i] = heading_entries[heading_entries.size() - 7 + i];
      const double expected = vo.predict(*mirror.orientationWindow(), history);
      ASSERT_TRUE(h);
      EXPECT_DOUBLE_EQ(*h, expected) << t;
      // The history matters: the exact prior everywhere would give another heading.
      if (t >= 2 * kG) {
        EXPECT_NE(
            *h, vo.predict(*mirror.orientationWindow(), Eigen::VectorXd::Constant(kG - 1, prior)));
      }
      ++vo_outputs;
    }
    heading_entries.push_back(h.value_or(prior));
    mirror.latest().heading_rad = heading_entries.back();
    mirror.latest().fix_m = fixAt(t);
    mirror.latest().clock_error_s = 4e-9;

    const std::optional<Eigen::Vector2d> r = chat.correctPosition(fixAt(t), 4e-9);
    if (mirror.full()) {
      // The sequence relative to the current fix; the output is fix + correction.
      Eigen::MatrixXd seq(kG, 2);
      for (int i = 0; i < kG - 1; ++i)
        seq.row(i) = (position_entries[position_entries.size() - 7 + i] - fixAt(t)).transpose();
      seq.row(kG - 1).setZero();
      const Eigen::Vector2d expected =
          fixAt(t) + vp.predictCorrection(*mirror.positionWindow(), seq);
      ASSERT_TRUE(r);
      EXPECT_DOUBLE_EQ(r->x(), expected.x()) << t;
      EXPECT_DOUBLE_EQ(r->y(), expected.y()) << t;
      ++vp_outputs;
    }
    position_entries.push_back(r.value_or(fixAt(t)));
    mirror.latest().position_m = position_entries.back();
  }
  EXPECT_EQ(vo_outputs, 20 - kG + 1);
  EXPECT_EQ(vp_outputs, 20 - kG + 1);
  ASSERT_TRUE(chat.lastHeading());
  EXPECT_DOUBLE_EQ(*chat.lastHeading(), heading_entries.back());
}

TEST(ChatTracker, MissingFixSkipsVpAndExtrapolatesTheSequence) {
  ChatTracker chat(smallVo(), smallVp(), LocalizationGeometry{});
  for (int t = 0; t < kG + 2; ++t) {
    chat.beginStep(estimates(t), selectedAt(t));
    chat.predictHeading(0.0);
    chat.correctPosition(fixAt(t), 4e-9);
  }
  const int n = chat.inputs().size();
  const Eigen::Vector2d p1 = *chat.inputs().at(n - 1).position_m;
  const Eigen::Vector2d p0 = *chat.inputs().at(n - 2).position_m;
  chat.beginStep(estimates(kG + 2), 0);
  EXPECT_TRUE(chat.predictHeading(0.0));  // VO-ChAT needs no fix
  EXPECT_FALSE(chat.correctPosition(std::nullopt, 0.0));
  const ChatStep& now = chat.inputs().latest();
  ASSERT_TRUE(now.position_m);
  EXPECT_TRUE(now.position_m->isApprox(2.0 * p1 - p0));
  EXPECT_FALSE(now.fix_m);
  EXPECT_FALSE(std::isfinite(now.clock_error_s));
  // The next step with a fix runs VP-ChAT again (the hole's clock is borrowed).
  chat.beginStep(estimates(kG + 3), 0);
  chat.predictHeading(0.0);
  EXPECT_TRUE(chat.correctPosition(fixAt(kG + 3), 4e-9));
}

// An outlier fix is treated as missing (no VP-ChAT output, the entry extrapolated); a track
// whose fixes stay away for more than kGateLockoutSteps re-anchors on them.
TEST(ChatTracker, OutlierFixesAreGatedThenTheTrackReanchors) {
  ChatTracker chat(std::nullopt, smallVp(), LocalizationGeometry{});
  int t = 0;
  for (; t < kG + 2; ++t) {
    chat.beginStep(estimates(t), 0);
    chat.predictHeading(0.0);
    ASSERT_EQ(chat.correctPosition(fixAt(t), 4e-9).has_value(), t >= kG - 1);
  }
  const Eigen::Vector2d jump(0.0, 40.0);
  for (int k = 1; k <= ChatTracker::kGateLockoutSteps; ++k, ++t) {
    chat.beginStep(estimates(t), 0);
    chat.predictHeading(0.0);
    const std::optional<Eigen::Vector2d> extrapolated = chat.inputs().extrapolatedPosition();
    EXPECT_FALSE(chat.correctPosition(fixAt(t) + jump, 4e-9)) << k;
    ASSERT_TRUE(chat.inputs().latest().position_m);
    EXPECT_TRUE(chat.inputs().latest().position_m->isApprox(*extrapolated));
    EXPECT_GT((*chat.inputs().latest().position_m - fixAt(t)).norm(), 0.0);
  }
  // One more: re-anchor (history dropped, the fix is the entry), then Gamma - 1 steps later
  // VP-ChAT runs again on the new track.
  chat.beginStep(estimates(t), 0);
  chat.predictHeading(0.0);
  EXPECT_FALSE(chat.correctPosition(fixAt(t) + jump, 4e-9));
  EXPECT_TRUE(chat.inputs().latest().position_m->isApprox(fixAt(t) + jump));
  ++t;
  int outputs = 0;
  for (int k = 0; k < kG; ++k, ++t) {
    chat.beginStep(estimates(t), 0);
    chat.predictHeading(0.0);
    if (chat.correctPosition(fixAt(t) + jump, 4e-9)) ++outputs;
  }
  EXPECT_GE(outputs, 1);
}

// A VP-ChAT whose correction is `offset` whatever its input (the output's spread ~0).
PositionNet constantCorrectionVp(const Eigen::Vector2d& offset) {
  PositionNet net = smallVp();
  Normalization n = net.normalization();
  n.output_mean = offset;
  n.output_std = Eigen::Vector2d(1e-6, 1e-6);
  net.setNormalization(n);
  return net;
}

// Corrections above kDivergedCorrection_m for kGateLockoutSteps steps in a row: the history is
// rebuilt from the fixes (no output at that step, the fix is the entry), and VP-ChAT runs
// again Gamma - 1 steps later. Corrections below it never trigger.
TEST(ChatTracker, ADivergedHistoryIsRebuiltFromTheFixes) {
  const Eigen::Vector2d big(1.2 * ChatTracker::kDivergedCorrection_m, 0.0);
  ChatTracker chat(std::nullopt, constantCorrectionVp(big), LocalizationGeometry{});
  int t = 0, outputs = 0;
  for (; outputs < ChatTracker::kGateLockoutSteps - 1; ++t) {
    chat.beginStep(estimates(t), 0);
    chat.predictHeading(0.0);
    const std::optional<Eigen::Vector2d> r = chat.correctPosition(fixAt(t), 4e-9);
    ASSERT_EQ(r.has_value(), t >= kG - 1) << t;
    if (r) {
      ++outputs;
      EXPECT_LT((*r - fixAt(t) - big).norm(), 1e-3);
    }
  }
  chat.beginStep(estimates(t), 0);
  chat.predictHeading(0.0);
  EXPECT_FALSE(chat.correctPosition(fixAt(t), 4e-9));
  EXPECT_EQ(*chat.inputs().latest().position_m, fixAt(t));
  EXPECT_FALSE(chat.inputs().at(chat.inputs().size() - 2).position_m);
  ++t;
  for (int k = 1; k < kG - 1; ++k, ++t) {
    chat.beginStep(estimates(t), 0);
    chat.predictHeading(0.0);
    EXPECT_FALSE(chat.correctPosition(fixAt(t), 4e-9)) << k;
  }
  chat.beginStep(estimates(t), 0);
  chat.predictHeading(0.0);
  EXPECT_TRUE(chat.correctPosition(fixAt(t), 4e-9));

  const Eigen::Vector2d small_offset(0.9 * ChatTracker::kDivergedCorrection_m, 0.0);
  ChatTracker fine(std::nullopt, constantCorrectionVp(small_offset), LocalizationGeometry{});
  for (t = 0; t < kG + 3 * ChatTracker::kGateLockoutSteps; ++t) {
    fine.beginStep(estimates(t), 0);
    fine.predictHeading(0.0);
    ASSERT_EQ(fine.correctPosition(fixAt(t), 4e-9).has_value(), t >= kG - 1) << t;
  }
}

TEST(ChatTracker, NoSelectedArrayRecordsThePrior) {
  ChatTracker chat(smallVo(), std::nullopt, LocalizationGeometry{});
  for (int t = 0; t < kG + 1; ++t) {
    chat.beginStep(estimates(t), t == kG ? -1 : 0);
    const std::optional<double> h = chat.predictHeading(0.01);
    EXPECT_EQ(h.has_value(), t == kG - 1);
    EXPECT_FALSE(chat.correctPosition(fixAt(t), 4e-9));  // no VP-ChAT model
  }
  EXPECT_DOUBLE_EQ(chat.currentHeading(), 0.01);
}

TEST(ChatTracker, WithoutNetsOnlyTheHistoryIsKept) {
  ChatTracker chat(std::nullopt, std::nullopt, LocalizationGeometry{});
  EXPECT_FALSE(chat.hasOrientationNet());
  EXPECT_FALSE(chat.hasPositionNet());
  for (int t = 0; t < kG + 2; ++t) {
    chat.beginStep(estimates(t), 0);
    EXPECT_FALSE(chat.predictHeading(0.0));
    EXPECT_FALSE(chat.correctPosition(fixAt(t), 4e-9));
  }
  EXPECT_EQ(chat.inputs().size(), kG);
  chat.reset();
  EXPECT_EQ(chat.inputs().size(), 0);
  EXPECT_FALSE(chat.lastHeading());
}

TEST(ChatTracker, VpAloneUsesTheCallersHeadings) {
  ChatTracker chat(std::nullopt, smallVp(), LocalizationGeometry{});
  int outputs = 0;
  for (int t = 0; t < kG + 2; ++t) {
    chat.beginStep(estimates(t), 1);
    EXPECT_FALSE(chat.predictHeading(0.001 * t));
    if (chat.correctPosition(fixAt(t), 4e-9)) ++outputs;
  }
  EXPECT_EQ(outputs, 3);
  EXPECT_DOUBLE_EQ(chat.inputs().at(0).heading_rad, 0.001 * 2);
}

TEST(ChatTracker, MismatchingNetsAndTooManyPathsAreErrors) {
  OrientationNetOptions o;
  o.chansta = small();
  o.chansta.history_length = 6;
  EXPECT_THROW(ChatTracker(OrientationNet(o), smallVp(), LocalizationGeometry{}),
               std::invalid_argument);
  ChatTracker chat(smallVo(), std::nullopt, LocalizationGeometry{});
  std::vector<ArrayChannelEstimate> e = estimates(0);
  e[2].z = ZMatrix::Zero(kN + 2, kZColumns);
  EXPECT_THROW(chat.beginStep(e, 0), std::invalid_argument);
}

TEST(ChatTracker, FromFilesLoadsAndNamesBadFiles) {
  const std::string fo = tempPath("vo.pt"), fp = tempPath("vp.pt"), junk = tempPath("junk.pt");
  smallVo().save(fo);
  smallVp().save(fp);
  {
    std::ofstream f(junk);
    f << "not a model";
  }
  const ChatTracker both = ChatTracker::fromFiles(fo, fp, LocalizationGeometry{});
  EXPECT_TRUE(both.hasOrientationNet() && both.hasPositionNet());
  EXPECT_EQ(both.orientationNet()->numParameters(), smallVo().numParameters());
  const ChatTracker vo_only = ChatTracker::fromFiles(fo, "", LocalizationGeometry{});
  EXPECT_FALSE(vo_only.hasPositionNet());
  const auto message = [&](const std::string& vo, const std::string& vp) -> std::string {
    try {
      ChatTracker::fromFiles(vo, vp, LocalizationGeometry{});
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(fp, "").find(fp), std::string::npos);  // a VP-ChAT file as VO-ChAT
  EXPECT_NE(message("", fo).find(fo), std::string::npos);  // a VO-ChAT file as VP-ChAT
  EXPECT_NE(message(junk, "").find(junk), std::string::npos);
  EXPECT_NE(message(tempPath("missing.pt"), "").find("missing.pt"), std::string::npos);
  std::filesystem::remove(fo);
  std::filesystem::remove(fp);
  std::filesystem::remove(junk);
}

// Fine-tuning rounds of `cosim train` keep the trained net's normalisation
// (TrainerOptions::fit_normalization = false) while the weights change.
TEST(ChatTracker, FineTuningKeepsTheNormalization) {
  OrientationNet net = smallVo();
  OrientationDataset d;
  for (int i = 0; i < 40; ++i) {
    ChatInputs in;
    for (int t = 0; t < kG; ++t) {
      ChatStep s = chatStepFromEstimates(estimates(i + t), 0);
      s.heading_rad = 0.01 * std::sin(0.1 * (i + t));
      in.push(s);
    }
    appendWindow(*in.orientationWindow(), &d.channels, &d.path_valid);
    for (int t = 0; t < kG - 1; ++t)
      d.heading_history_rad.push_back(static_cast<float>(in.at(t).heading_rad));
    d.heading_rad.push_back(static_cast<float>(in.latest().heading_rad));
  }
  TrainerOptions o;
  o.max_epochs = 2;
  o.validation_fraction = 0.0;
  o.fit_normalization = false;
  const Normalization before = net.normalization();
  const ChatInputs probe = [] {
    ChatInputs in;
    for (int t = 0; t < kG; ++t) in.push(chatStepFromEstimates(estimates(t), 0));
    return in;
  }();
  const double out_before = net.predict(*probe.orientationWindow(), Eigen::VectorXd::Zero(kG - 1));
  Trainer(o).train(net, d);
  EXPECT_TRUE(net.normalization().z_mean.isApprox(before.z_mean));
  EXPECT_TRUE(net.normalization().z_std.isApprox(before.z_std));
  EXPECT_TRUE(net.normalization().history_std.isApprox(before.history_std));
  EXPECT_NE(net.predict(*probe.orientationWindow(), Eigen::VectorXd::Zero(kG - 1)), out_before);
  o.fit_normalization = true;
  Trainer(o).train(net, d);
  EXPECT_FALSE(net.normalization().history_std.isApprox(before.history_std));
}

}  // namespace
}  // namespace canyon::tracker::nets
