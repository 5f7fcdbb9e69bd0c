// `cosim train vo|vp` and `cosim evaluate-nets` on a tiny synthetic dataset (LOS + one wall
// reflection seen by the four roof arrays): training samples equal the inference inputs, the
// loss goes down, the models load back, the evaluation runs, bad inputs give clear errors.
#include "cosim/commands/TrainCommand.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "channel/radio/Constants.h"
#include "cosim/commands/NetsDataset.h"
#include "cosim/loop/RecordReplay.h"
#include "cosim/records/TrajectoryFile.h"
#include "tracker/nets/TrainingSamples.h"
#include "tracker/pipeline/ReceiverPipeline.h"

namespace canyon::cosim {
namespace {

namespace fs = std::filesystem;
using tracker::nets::ChannelWindow;
using tracker::nets::ChatTracker;

constexpr int kN = 5;

fs::path tempDir() {
  const fs::path d =
      fs::temp_directory_path() / ("canyon_train_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Removes the temporary directory after the last test.
class TempDirCleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(tempDir()); }
};
const ::testing::Environment* const kCleanup =
    ::testing::AddGlobalTestEnvironment(new TempDirCleanup);

double wrap(double a) {
  return std::remainder(a, 2.0 * kPi);
}

// One trajectory: the ego drives along +x near y = -1.75 with a slowly oscillating heading; each
// array sees the LOS to the BS (when in front of it) and the reflection off a wall at y = 15 m;
// measured with small angle / delay noise and a clock error; rows 2..4 undetected.
TrajectoryRecord syntheticTrajectory(int index, const std::string& split, int steps) {
  std::mt19937 rng(100 + index);
  std::normal_distribution<double> n(0.0, 1.0);
  const radio::BsArray bs;
  const radio::EgoArrayLayout ego;
  TrajectoryRecord r;
  r.index = index;
  r.seed = 1 + index;
  r.split = split;
  r.num_paths = kN;
  r.dt_s = 0.01;
  Eigen::Vector2d xy(70.0 + 9.0 * index, -1.75 + 0.1 * index);
  const double v = 16.7, phase = 0.7 * index, clock0 = (3.0 + index) * 1e-9;
  for (int t = 0; t < steps; ++t) {
    TrajectoryStep s;
    s.step = t;
    s.time_s = t * r.dt_s;
    const double heading = 0.03 * std::sin(2.0 * s.time_s + phase);
    s.true_heading_rad = heading;
    s.true_xy_m = xy;
    s.true_speed_mps = v;
    s.true_clock_error_s = clock0 + 2e-8 * s.time_s;
    double best = 0.0;
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      s.z[a] = tracker::ZMatrix::Zero(kN, tracker::kZColumns);
      s.z_detected[a].assign(kN, 0);
      const Eigen::Vector3d pa = ego.worldPosition(a, xy, heading);
      const Eigen::Vector3d image(bs.position_world_m.x(), 30.0 - bs.position_world_m.y(),
                                  bs.position_world_m.z());
      int row = 0;
      for (int k = 0; k < 2; ++k) {  // 0: LOS, 1: reflection (via the BS's image)
        const Eigen::Vector3d src = k == 0 ? bs.position_world_m : image;
        const Eigen::Vector3d d = src - pa;  // toward the (image) BS
        const radio::Direction aoa = tracker::directionOf(d);
        const double local_az = wrap(aoa.az_rad - ego.worldBoresightAz(a, heading));
        if (std::abs(local_az) > 1.3) continue;  // behind the array
        Eigen::Vector3d dep = -d;                // from the (image) BS toward the array
        if (k == 1) dep.y() = -dep.y();          // the real departure is mirrored by the wall
        const radio::Direction aod = tracker::directionOf(dep);
        const double gain = (k == 0 ? 1.0 : 0.4) * 1e-4 / d.norm() * std::cos(0.8 * local_az);
        s.z[a].row(row) << gain,
            d.norm() / kSpeedOfLight_mps + s.true_clock_error_s + 0.05e-9 * n(rng),
            local_az + 0.002 * n(rng), aoa.el_rad + 0.002 * n(rng),
            wrap(aod.az_rad - bs.boresight_az_world_rad) + 0.001 * n(rng),
            aod.el_rad + 0.001 * n(rng);
        s.z_detected[a][row] = 1;
        if (gain > best) {
          best = gain;
          s.selected_array = a;
        }
        ++row;
      }
      for (int l = row; l < kN; ++l) {  // undetected leftovers
        s.z[a].row(l) << 1e-9, 80e-9 + 1e-9 * l, 0.1 * l, 0.0, 0.0, 0.0;
      }
    }
    r.steps.push_back(s);
    xy += v * r.dt_s * Eigen::Vector2d(std::cos(heading), std::sin(heading));
  }
  return r;
}

std::vector<TrajectoryRecord> syntheticDataset(int train, int test, int steps) {
  std::vector<TrajectoryRecord> out;
  for (int i = 0; i < train + test; ++i)
    out.push_back(syntheticTrajectory(i, i < train ? "train" : "test", steps));
  return out;
}

fs::path writeDataset(const std::vector<TrajectoryRecord>& records, const std::string& name) {
  const fs::path p = tempDir() / name;
  TrajectoryFileWriter w(p, "");
  for (const TrajectoryRecord& r : records) w.write(r);
  w.close();
  return p;
}

tracker::nets::OrientationNet smallVo() {
  tracker::nets::OrientationNetOptions o;
  o.chansta.key_dim = 8;
  o.chansta.value_dim = 16;
  tracker::nets::OrientationNet net(o);
  // Untrained, but with headings of the data's scale (a few mrad), so the fixes are good.
  tracker::nets::Normalization n;
  n.z_mean << 1e-6, 60e-9, 0.0, 0.0, 0.0, 0.0;
  n.z_std << 1e-6, 10e-9, 0.01, 0.3, 1.0, 0.3;
  n.history_mean = Eigen::VectorXd::Constant(1, 0.0);
  n.history_std = Eigen::VectorXd::Constant(1, 0.002);
  net.setNormalization(n);
  return net;
}

// Runs the cosim executable; returns its exit code, stdout+stderr in *output.
int cosim(const std::string& args, std::string* output) {
  const fs::path log = tempDir() / "cosim_output.txt";
  const std::string cmd =
      std::string(COSIM_EXECUTABLE) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream f(log);
  std::stringstream ss;
  ss << f.rdbuf();
  *output = ss.str();
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::vector<std::vector<double>> readLossCsv(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "epoch,train_loss,val_loss,learning_rate,seconds,round");
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// The samples `cosim train` builds from a record hold exactly the windows the nets read when the
// receiver pipeline (the loop's, tracker::ReceiverPipeline) runs on the record, and the targets
// are the truth (VO-ChAT) and truth - the pipeline's fix (VP-ChAT).
TEST(TrainCommand, TrainingSamplesEqualTheInferenceInputs) {
  const TrajectoryRecord rec = syntheticTrajectory(0, "train", 30);
  const tracker::nets::ChatInputsOptions options;
  const tracker::nets::OrientationDataset vo_samples = tracker::nets::orientationSamples(
      labelledTrajectories({rec}), options, tracker::nets::HistorySource::kTruth);
  ChatTracker chat(smallVo(), std::nullopt, tracker::LocalizationGeometry{});
  const std::vector<ReplayStep> replay = replayTrajectory(rec, chat, 0.0);
  const std::vector<std::vector<ReplayStep>> replays{replay};
  const tracker::nets::PositionDataset vp_samples = tracker::nets::positionSamples(
      labelledTrajectories({rec}, &replays), options, tracker::nets::HistorySource::kTruth);
  ASSERT_EQ(vo_samples.size(), 30 - 7);
  ASSERT_GT(vp_samples.size(), 15);

  // The pipeline itself, step by step, and the windows its nets read.
  ChatTracker loop(smallVo(), std::nullopt, tracker::LocalizationGeometry{});
  tracker::ReceiverPipelineOptions po;
  po.ukf = false;
  tracker::ReceiverPipeline pipeline(geometryOfRecord(rec), po, &loop);
  const CosimConfig config = configOfRecord(rec);
  std::vector<float> vo_channels, vp_channels;
  std::vector<std::uint8_t> vo_valid, vp_valid;
  std::vector<Eigen::Vector2d> fixes, truths;
  for (const TrajectoryStep& s : rec.steps) {
    const tracker::ReceiverOutput& r =
        pipeline.step(receiverInputOf(s, config, tracker::OrientationInput{}));
    if (const std::optional<ChannelWindow> w = loop.inputs().orientationWindow())
      tracker::nets::appendWindow(*w, &vo_channels, &vo_valid);
    if (!r.wls_ok) continue;
    if (const std::optional<ChannelWindow> w = loop.inputs().positionWindow()) {
      tracker::nets::appendWindow(*w, &vp_channels, &vp_valid);
      fixes.push_back(r.wls_m);
      truths.push_back(s.true_xy_m);
    }
  }
  EXPECT_EQ(vo_channels, vo_samples.channels);
  EXPECT_EQ(vo_valid, vo_samples.path_valid);
  EXPECT_EQ(vp_channels, vp_samples.channels);
  EXPECT_EQ(vp_valid, vp_samples.path_valid);
  // The position sequence is relative to the current fix (last row 0) and the target is
  // truth - the pipeline's fix.
  ASSERT_EQ(fixes.size(), static_cast<std::size_t>(vp_samples.size()));
  for (int i = 0; i < vp_samples.size(); ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    EXPECT_EQ(vp_samples.positions_m[k * 16 + 14], 0.0f);
    EXPECT_EQ(vp_samples.positions_m[k * 16 + 15], 0.0f);
    EXPECT_FLOAT_EQ(vp_samples.correction_m[k * 2],
                    static_cast<float>(truths[k].x() - fixes[k].x()));
    EXPECT_FLOAT_EQ(vp_samples.correction_m[k * 2 + 1],
                    static_cast<float>(truths[k].y() - fixes[k].y()));
  }
  // Targets: the true heading for VO-ChAT, at every window's last step.
  for (int i = 0; i < vo_samples.size(); ++i)
    EXPECT_FLOAT_EQ(
        vo_samples.heading_rad[static_cast<std::size_t>(i)],
        static_cast<float>(rec.steps[static_cast<std::size_t>(i) + 7].true_heading_rad));
  // History entries: the truth in round 1; the replay's own headings with kOwn.
  const tracker::nets::OrientationDataset own = tracker::nets::orientationSamples(
      labelledTrajectories({rec}, &replays), options, tracker::nets::HistorySource::kOwn);
  ASSERT_EQ(own.size(), vo_samples.size());
  EXPECT_FLOAT_EQ(own.heading_history_rad.back(),
                  static_cast<float>(replay[28].vochat_heading_rad));
  EXPECT_FLOAT_EQ(vo_samples.heading_history_rad.back(),
                  static_cast<float>(rec.steps[28].true_heading_rad));
}

TEST(TrainCommand, TrainVoThenVpThenEvaluate) {
  const fs::path data = writeDataset(syntheticDataset(4, 1, 40), "tiny.h5");
  const fs::path dir = tempDir() / "models";
  const std::string vo = (dir / "vo.pt").string(), vp = (dir / "vp.pt").string();
  std::string out;
  ASSERT_EQ(
      cosim("train vo --data " + data.string() + " --out " + vo + " --epochs 6 --rounds 1", &out),
      0)
      << out;
  EXPECT_NE(out.find("round 1 epoch    6/6"), std::string::npos) << out;
  EXPECT_NE(out.find("4 train trajectories"), std::string::npos) << out;
  ASSERT_TRUE(fs::exists(vo));
  EXPECT_TRUE(fs::exists(vo + ".loss.png"));
  const std::vector<std::vector<double>> loss = readLossCsv(vo + ".loss.csv");
  ASSERT_EQ(loss.size(), 6u);
  EXPECT_LT(loss.back()[1], loss.front()[1]);  // train loss goes down
  const tracker::nets::OrientationNet net = tracker::nets::OrientationNet::load(vo);
  EXPECT_EQ(net.options().chansta.num_paths, kN);

  // Two rounds: the second fine-tunes on own-history samples (loss file rows of round 2).
  ASSERT_EQ(cosim("train vp --data " + data.string() + " --vo " + vo + " --out " + vp +
                      " --epochs 4 --rounds 2 --finetune-epochs 2 --no-plot",
                  &out),
            0)
      << out;
  EXPECT_FALSE(fs::exists(vp + ".loss.png"));
  EXPECT_FALSE(fs::exists(vp + ".round.tmp"));
  const std::vector<std::vector<double>> vp_loss = readLossCsv(vp + ".loss.csv");
  ASSERT_EQ(vp_loss.size(), 6u);
  EXPECT_EQ(vp_loss[3][5], 1.0);
  EXPECT_EQ(vp_loss[4][5], 2.0);
  EXPECT_NE(out.find("round 2: fine-tuning on"), std::string::npos) << out;
  EXPECT_NE(out.find("own-history position error on the train trajectories"), std::string::npos)
      << out;
  EXPECT_NO_THROW(tracker::nets::PositionNet::load(vp));

  const fs::path eval = tempDir() / "eval";
  ASSERT_EQ(cosim("evaluate-nets --data " + data.string() + " --vo " + vo + " --vp " + vp +
                      " --out " + eval.string(),
                  &out),
            0)
      << out;
  EXPECT_TRUE(fs::exists(eval / "summary.json"));
  std::ifstream csv(eval / "steps.csv");
  std::string header, line;
  std::getline(csv, header);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 40);  // the one test trajectory
  EXPECT_NE(out.find("VP-ChAT [m]"), std::string::npos) << out;
  // The earlier result is kept unless --overwrite asks for its replacement.
  const std::string again =
      "evaluate-nets --data " + data.string() + " --vo " + vo + " --out " + eval.string();
  EXPECT_EQ(cosim(again, &out), 2) << out;
  EXPECT_NE(out.find("--overwrite"), std::string::npos) << out;
  EXPECT_EQ(cosim(again + " --overwrite", &out), 0) << out;
  EXPECT_EQ(out.find("VP-ChAT [m]"), std::string::npos) << out;  // the rerun had no VP-ChAT
}

// Several --data files: their train trajectories are pooled, with distinct trajectory numbers
// (the validation split's groups).
TEST(TrainCommand, SeveralDatasetsArePooled) {
  const fs::path a = writeDataset(syntheticDataset(2, 1, 30), "pool_a.h5");
  const fs::path b = writeDataset(syntheticDataset(3, 1, 30), "pool_b.h5");
  const std::vector<TrajectoryRecord> pooled = trainSplitOf({a.string(), b.string()});
  ASSERT_EQ(pooled.size(), 5u);
  std::vector<int> groups;
  for (const TrajectoryRecord& r : pooled) groups.push_back(r.index);
  EXPECT_EQ(groups, (std::vector<int>{0, 1, 2, 3, 4}));
  std::string out;
  ASSERT_EQ(cosim("train vo --data " + a.string() + " --data " + b.string() + " --out " +
                      (tempDir() / "pool" / "vo.pt").string() + " --epochs 1 --rounds 1 --no-plot",
                  &out),
            0)
      << out;
  EXPECT_NE(out.find("VO-ChAT: 5 train trajectories"), std::string::npos) << out;
  EXPECT_THROW(trainSplitOf({}), std::invalid_argument);
  EXPECT_THROW(trainSplitOf({a.string(), (tempDir() / "missing.h5").string()}), std::runtime_error);
}

TEST(TrainCommand, SameSeedSameLosses) {
  const fs::path data = writeDataset(syntheticDataset(3, 1, 30), "seed.h5");
  const fs::path dir = tempDir() / "seed";
  std::string out;
  for (const char* name : {"a.pt", "b.pt"}) {
    ASSERT_EQ(cosim("train vo --data " + data.string() + " --out " + (dir / name).string() +
                        " --epochs 3 --rounds 1 --seed 9 --no-plot",
                    &out),
              0)
        << out;
  }
  const auto a = readLossCsv(dir / "a.pt.loss.csv"), b = readLossCsv(dir / "b.pt.loss.csv");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i][1], b[i][1]);
    EXPECT_EQ(a[i][2], b[i][2]);
  }
}

TEST(TrainCommand, ClearErrorsAndNothingWritten) {
  const fs::path dir = tempDir() / "errors";
  fs::create_directories(dir);
  const fs::path junk = dir / "junk.h5";
  {
    std::ofstream f(junk);
    f << "not an HDF5 file";
  }
  const std::string model = (dir / "m.pt").string();
  std::string out;
  // Corrupt and missing datasets.
  EXPECT_EQ(cosim("train vo --data " + junk.string() + " --out " + model, &out), 1);
  EXPECT_NE(out.find(junk.string()), std::string::npos) << out;
  EXPECT_EQ(cosim("train vo --data " + (dir / "none.h5").string() + " --out " + model, &out), 1);
  EXPECT_NE(out.find("none.h5"), std::string::npos) << out;
  // No train split.
  const fs::path only_test = writeDataset(syntheticDataset(0, 1, 20), "only_test.h5");
  EXPECT_EQ(cosim("train vo --data " + only_test.string() + " --out " + model, &out), 1);
  EXPECT_NE(out.find("split = train"), std::string::npos) << out;
  // Bad kind, vp without --vo, a VP-ChAT model given as VO-ChAT.
  EXPECT_NE(cosim("train xx --data " + only_test.string() + " --out " + model, &out), 0);
  EXPECT_NE(out.find("'xx'"), std::string::npos) << out;
  EXPECT_NE(cosim("train vp --data " + only_test.string() + " --out " + model, &out), 0);
  EXPECT_NE(out.find("--vo"), std::string::npos) << out;
  const std::string vp_file = (dir / "a_vp.pt").string();
  tracker::nets::PositionNet().save(vp_file);
  EXPECT_EQ(
      cosim("train vp --data " + only_test.string() + " --vo " + vp_file + " --out " + model, &out),
      1);
  EXPECT_NE(out.find(vp_file), std::string::npos) << out;
  EXPECT_EQ(cosim("evaluate-nets --data " + only_test.string() + " --vo " + vp_file + " --out " +
                      (dir / "eval").string(),
                  &out),
            1);
  EXPECT_NE(out.find(vp_file), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(model));
  EXPECT_FALSE(fs::exists(model + ".loss.csv"));
  EXPECT_FALSE(fs::exists(dir / "eval"));
}

}  // namespace
}  // namespace canyon::cosim
