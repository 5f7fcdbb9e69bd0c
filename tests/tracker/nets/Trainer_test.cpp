// Training on tiny synthetic datasets: the loss goes down, the schedule, the callback, the
// split by groups, early stopping and reproducibility with a seed.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "tracker/nets/ChatNets.h"
#include "tracker/nets/Trainer.h"

namespace canyon::tracker::nets {
namespace {

constexpr int kG = 8, kN = 5;

// Heading = a smooth function of the angles: each path's global direction phi_l is seen at the
// BS as the AoD and at the vehicle as AoA = phi_l - heading, so heading = AoD - AoA; the
// headings drift slowly along a window.
OrientationDataset orientationData(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  OrientationDataset d;
  d.history_length = kG;
  d.num_paths = kN;
  for (int i = 0; i < n; ++i) {
    const float w0 = 0.3f * u(rng), rate = 0.02f * u(rng);
    float phi[kN];
    for (float& p : phi) p = u(rng);
    for (int t = 0; t < kG; ++t) {
      const float heading = w0 + rate * t;
      for (int l = 0; l < kN; ++l) {
        const float aod = phi[l] + 0.01f * t;
        d.channels.insert(d.channels.end(), {1e-6f * (1.5f + u(rng)), 60e-9f + 5e-9f * u(rng),
                                             aod - heading, 0.1f * u(rng), aod, 0.1f * u(rng)});
        d.path_valid.push_back(l == kN - 1 && (i + t) % 3 == 0 ? 0 : 1);
      }
      if (t < kG - 1) d.heading_history_rad.push_back(heading);
    }
    d.heading_rad.push_back(w0 + rate * (kG - 1));
    d.group.push_back(i / 10);
  }
  return d;
}

// Single-shot fix biased by a function of the channel: correction = -(0.5 AoA_el, 0.3 AoD_az)
// of the strongest path at the last step.
PositionDataset positionData(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  PositionDataset d;
  d.history_length = kG;
  d.num_paths = kN;
  for (int i = 0; i < n; ++i) {
    const float x0 = 100.0f * u(rng), y0 = -1.75f + 0.5f * u(rng), v = 16.7f * 0.01f;
    float last_el = 0, last_az = 0;
    for (int t = 0; t < kG; ++t) {
      for (int l = 0; l < kN; ++l) {
        const float el = 0.3f * u(rng), az = u(rng);
        d.channels.insert(d.channels.end(),
                          {1e-6f * (2.0f - 0.3f * l), 60e-9f + 5e-9f * u(rng), az, el, az, el});
        if (t == kG - 1 && l == 0) {
          last_el = el;
          last_az = az;
        }
      }
    }
    const float bx = 0.5f * last_el, by = 0.3f * last_az;
    for (int t = 0; t < kG; ++t) {
      const float x = x0 + v * t;
      d.positions_m.push_back(t < kG - 1 ? x : x + bx);
      d.positions_m.push_back(t < kG - 1 ? y0 : y0 + by);
    }
    d.correction_m.push_back(-bx);
    d.correction_m.push_back(-by);
  }
  return d;
}

TEST(Trainer, OptionsAndDatasetValidation) {
  std::string why;
  EXPECT_TRUE(TrainerOptions{}.IsValid(&why));
  TrainerOptions o;
  o.lr_decay = 1.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("lr_decay"), std::string::npos) << why;
  EXPECT_THROW(Trainer{o}, std::invalid_argument);
  OrientationDataset d = orientationData(4, 1);
  EXPECT_TRUE(d.IsValid(&why)) << why;
  d.heading_history_rad.pop_back();
  EXPECT_FALSE(d.IsValid(&why));
  EXPECT_NE(why.find("heading_history_rad"), std::string::npos) << why;
  PositionDataset p = positionData(4, 1);
  EXPECT_TRUE(p.IsValid(&why)) << why;
  p.channels.push_back(0.0f);
  EXPECT_FALSE(p.IsValid(&why));
  OrientationNetOptions wrong;
  wrong.chansta.num_paths = 4;
  OrientationNet net(wrong);
  EXPECT_THROW(Trainer{}.train(net, orientationData(8, 1)), std::invalid_argument);
}

TEST(Trainer, OrientationLossGoesDownAndScheduleIsThePapers) {
  const OrientationDataset data = orientationData(160, 2);
  TrainerOptions o;
  o.max_epochs = 12;
  o.lr_decay_epochs = 5;  // a short schedule to see the decay within the run
  o.validation_fraction = 0.25;
  int calls = 0;
  o.on_epoch = [&](const EpochStats& s) {
    ++calls;
    std::printf("[vo] epoch %d train %.4f val %.4f lr %.2e\n", s.epoch, s.train_loss, s.val_loss,
                s.learning_rate);
  };
  OrientationNet net;
  const double before = Trainer::evaluate(net, data);
  const TrainingHistory h = Trainer(o).train(net, data);
  ASSERT_EQ(static_cast<int>(h.epochs.size()), calls);
  ASSERT_GE(calls, 2);
  EXPECT_EQ(h.num_val_samples, 40);  // 4 of 16 groups of 10
  EXPECT_DOUBLE_EQ(h.epochs[0].learning_rate, 1e-3);
  EXPECT_DOUBLE_EQ(h.epochs[5].learning_rate, 1e-3 * 0.95);
  EXPECT_LT(h.epochs.back().train_loss, 0.5 * h.epochs.front().train_loss);
  EXPECT_LT(h.best_val_loss, h.epochs.front().val_loss);
  // The net holds the best epoch's weights (normalisation set from the training split).
  EXPECT_LT(Trainer::evaluate(net, data), before);
  EXPECT_GT(net.normalization().z_std[0], 0.0);
}

TEST(Trainer, PositionLossGoesDown) {
  const PositionDataset data = positionData(160, 3);
  TrainerOptions o;
  o.max_epochs = 12;
  o.validation_fraction = 0.25;
  o.on_epoch = [](const EpochStats& s) {
    std::printf("[vp] epoch %d train %.4f val %.4f\n", s.epoch, s.train_loss, s.val_loss);
  };
  PositionNet net;
  const TrainingHistory h = Trainer(o).train(net, data);
  EXPECT_LT(h.epochs.back().train_loss, 0.7 * h.epochs.front().train_loss);
  EXPECT_LT(h.best_val_loss, h.epochs.front().val_loss);
}

TEST(Trainer, ReproducibleWithASeedAndEarlyStopping) {
  const OrientationDataset data = orientationData(40, 4);
  TrainerOptions o;
  o.max_epochs = 3;
  OrientationNet a, b;
  const TrainingHistory ha = Trainer(o).train(a, data);
  const TrainingHistory hb = Trainer(o).train(b, data);
  ASSERT_EQ(ha.epochs.size(), hb.epochs.size());
  for (std::size_t i = 0; i < ha.epochs.size(); ++i) {
    EXPECT_EQ(ha.epochs[i].train_loss, hb.epochs[i].train_loss);
    EXPECT_EQ(ha.epochs[i].val_loss, hb.epochs[i].val_loss);
  }
  // A learning rate so large that validation never improves after epoch 1 stops at patience.
  TrainerOptions s;
  s.max_epochs = 50;
  s.patience = 2;
  s.learning_rate = 10.0;
  OrientationNet c;
  const TrainingHistory hc = Trainer(s).train(c, data);
  EXPECT_TRUE(hc.stopped_early || static_cast<int>(hc.epochs.size()) == s.max_epochs);
  EXPECT_LE(static_cast<int>(hc.epochs.size()), hc.best_epoch + s.patience);
}

TEST(Trainer, ChannelAugmentationIsSeededPerturbsTrainingOnlyAndIsChecked) {
  const OrientationDataset data = orientationData(40, 4);
  TrainerOptions plain;
  plain.max_epochs = 3;
  TrainerOptions aug = plain;
  aug.channel_augmentation.miss_probability = 0.3;
  aug.channel_augmentation.extra_probability = 0.3;
  aug.channel_augmentation.delay_sd_s = 0.1e-9;
  aug.channel_augmentation.angle_sd_rad = 0.005;
  OrientationNet a, b, c;
  const TrainingHistory ha = Trainer(aug).train(a, data);
  const TrainingHistory hb = Trainer(aug).train(b, data);
  const TrainingHistory hc = Trainer(plain).train(c, data);
  ASSERT_EQ(ha.epochs.size(), hb.epochs.size());
  for (std::size_t i = 0; i < ha.epochs.size(); ++i)
    EXPECT_EQ(ha.epochs[i].train_loss, hb.epochs[i].train_loss);  // seeded
  // The first epoch starts from the same weights: its training loss sees perturbed batches,
  // while the validation split is never perturbed.
  EXPECT_NE(ha.epochs[0].train_loss, hc.epochs[0].train_loss);
  EXPECT_EQ(Trainer::evaluate(a, data), Trainer::evaluate(b, data));
  for (const auto& [field, bad] : std::vector<std::pair<std::string, ChannelAugmentation>>{
           {"miss_probability", {1.0, 0, 0, 0}},
           {"extra_probability", {0, -0.1, 0, 0}},
           {"delay_sd_s", {0, 0, -1e-9, 0}},
           {"angle_sd_rad", {0, 0, 0, std::nan("")}}}) {
    TrainerOptions o;
    o.channel_augmentation = bad;
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
  }
}

}  // namespace
}  // namespace canyon::tracker::nets
