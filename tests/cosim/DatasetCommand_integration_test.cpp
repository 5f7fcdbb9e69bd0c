// `cosim dataset`: two short trajectories through worker processes into one HDF5 file; the
// file's truth matches a rerun of a trajectory from its own config_ini; bad arguments leave
// nothing behind.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cosim/commands/DatasetCommand.h"
#include "cosim/records/TrajectoryFile.h"
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {

namespace fs = std::filesystem;
const std::string kIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";
constexpr int kSteps = 30;

fs::path tempDir(const std::string& name) {
  // Per process: another clone's suite may run at the same time and share /tmp.
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using canyon::cosim::testing::slurp;

/// Rows of a CSV file (header skipped), split at commas.
std::vector<std::vector<std::string>> csvRows(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

TEST(CosimDataset, TwoTrajectoriesIntoOneFileMatchingTheirRuns) {
  const fs::path dir = tempDir("canyon_dataset_it");
  const fs::path out = dir / "ds.h5";
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " dataset --config " + kIni +
                          " --trajectories 2 --test-trajectories 1 --jobs 2 --set run.duration_s=" +
                          std::to_string(kSteps * 0.01) + " --out " + out.string() + " >" +
                          (dir / "log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "log");
  EXPECT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial.d")) << "temporary directory left";
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));

  const std::vector<TrajectoryRecord> records = readTrajectoryFile(out);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].index, 0);
  EXPECT_EQ(records[1].index, 1);
  EXPECT_EQ(records[0].split, "train");
  EXPECT_EQ(records[1].split, "test");
  EXPECT_NE(records[0].seed, records[1].seed);
  EXPECT_NE(records[0].start_x_m, records[1].start_x_m);

  // The plan the command followed (deterministic) and the range it drew from.
  DatasetRequest request;
  request.config_file = kIni;
  request.overrides = {"run.duration_s=" + std::to_string(kSteps * 0.01)};
  request.out_file = out;
  request.overwrite = true;  // the file written above
  request.num_trajectories = 2;
  request.num_test_trajectories = 1;
  const DatasetPlan plan = planDataset(request);
  for (const TrajectoryRecord& r : records) {
    SCOPED_TRACE("trajectory " + std::to_string(r.index));
    EXPECT_EQ(r.seed, plan.trajectories[r.index].seed);
    EXPECT_NEAR(r.start_x_m, plan.trajectories[r.index].start_x_m, 1e-9);
    EXPECT_GE(r.start_x_m, plan.start_x_min_m);
    EXPECT_LE(r.start_x_m, plan.start_x_max_m);
    EXPECT_EQ(r.lane, 3);
    EXPECT_EQ(r.end, "completed");
    EXPECT_EQ(r.num_paths, 5);
    ASSERT_EQ(r.steps.size(), static_cast<std::size_t>(kSteps));
    // The paper profile's pre-roll arrives a few centimetres short of the start (CoSimulation).
    EXPECT_NEAR(r.steps.front().true_xy_m.x(), r.start_x_m, 0.05);
    int detected = 0;
    for (const TrajectoryStep& s : r.steps) {
      for (int a = 0; a < radio::kNumEgoArrays; ++a) {
        EXPECT_EQ(s.z[a].rows(), 5);
        EXPECT_EQ(s.z_detected[a].size(), 5u);
        for (std::uint8_t d : s.z_detected[a]) detected += d;
        bool has_los = false;
        for (const channel::Path& p : s.true_paths[a]) has_los = has_los || p.order == 0;
        EXPECT_EQ(s.los[a], has_los);
        EXPECT_FALSE(s.true_paths[a].empty());
      }
      EXPECT_GE(s.selected_array, -1);
      EXPECT_LT(s.selected_array, radio::kNumEgoArrays);
    }
    EXPECT_GT(detected, kSteps);  // the tracker found paths
  }

  // Rerun trajectory 1 from the config_ini it carries: the same truth as the dataset and as
  // the run's own ego.csv (its records.h5 holds the same trajectory).
  const fs::path ini = dir / "t1.ini";
  std::ofstream(ini) << records[1].config_ini;
  const fs::path run = dir / "run1";
  const std::string rerun = std::string(COSIM_EXECUTABLE) + " run --config " + ini.string() +
                            " --out " + run.string() + " >" + (dir / "run.log").string() + " 2>&1";
  ASSERT_EQ(std::system(rerun.c_str()), 0) << slurp(dir / "run.log");
  const auto ego = csvRows(run / "ego.csv");
  ASSERT_EQ(ego.size(), static_cast<std::size_t>(kSteps));
  const TrajectoryRecord& r = records[1];
  for (int t = 0; t < kSteps; ++t) {
    const TrajectoryStep& s = r.steps[t];
    EXPECT_EQ(s.step, std::stoi(ego[t][0]));
    EXPECT_NEAR(s.time_s, std::stod(ego[t][1]), 1e-9);
    EXPECT_NEAR(s.true_xy_m.x(), std::stod(ego[t][2]), 1e-6);
    EXPECT_NEAR(s.true_xy_m.y(), std::stod(ego[t][3]), 1e-6);
    EXPECT_NEAR(s.true_heading_rad * 180.0 / M_PI, std::stod(ego[t][4]), 1e-6);
    EXPECT_NEAR(s.true_speed_mps, std::stod(ego[t][5]), 1e-6);
  }
  const auto radio_rows = csvRows(run / "radio.csv");  // step,array,num_paths,los,...
  ASSERT_EQ(radio_rows.size(), static_cast<std::size_t>(kSteps * radio::kNumEgoArrays));
  for (const auto& row : radio_rows) {
    const TrajectoryStep& s = r.steps[std::stoi(row[0])];
    const int a = std::stoi(row[1]);
    EXPECT_EQ(s.true_paths[a].size(), std::stoul(row[2]));
    EXPECT_EQ(s.los[a], row[3] == "1");
  }
  const std::vector<TrajectoryRecord> again = readTrajectoryFile(run / "records.h5");
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].seed, r.seed);
  EXPECT_EQ(again[0].config_ini, r.config_ini);
  ASSERT_EQ(again[0].steps.size(), r.steps.size());
  for (int t = 0; t < kSteps; ++t) {
    EXPECT_EQ(again[0].steps[t].true_xy_m, r.steps[t].true_xy_m);
    EXPECT_EQ(again[0].steps[t].true_clock_error_s, r.steps[t].true_clock_error_s);
    EXPECT_EQ(again[0].steps[t].z[0], r.steps[t].z[0]);  // same seed: same estimates
  }
}

TEST(CosimDataset, LanesAndSpeedsAreDrawnPerTrajectoryWithTheirOwnStartRanges) {
  const fs::path dir = tempDir("canyon_dataset_lanes");
  DatasetRequest request;
  request.config_file = kIni;
  request.out_file = dir / "ds.h5";
  request.num_trajectories = 24;
  request.lanes = "0,3";
  request.speeds_kmh = "30,60";
  const DatasetPlan plan = planDataset(request);
  ASSERT_EQ(plan.trajectories.size(), 24u);
  std::map<std::pair<std::string, std::string>, int> seen;
  for (const DatasetTrajectory& t : plan.trajectories) {
    SCOPED_TRACE(t.index);
    ASSERT_TRUE(t.lane == "0" || t.lane == "3") << t.lane;
    ASSERT_TRUE(t.speed_kmh == "30" || t.speed_kmh == "60") << t.speed_kmh;
    ++seen[{t.lane, t.speed_kmh}];
    // The start lies in the BS-covered range of its own lane and speed.
    const CosimConfig c =
        loadCosimConfig(kIni, {"ego.lane=" + t.lane, "ego.speed_kmh=" + t.speed_kmh});
    const StartRange r = egoCoveredStartRange(c);
    EXPECT_GE(t.start_x_m, r.min_x_m - 1e-9);
    EXPECT_LE(t.start_x_m, r.max_x_m + 1e-9);
    // The overrides carry them to the worker's run.
    const CosimConfig run = loadCosimConfig(kIni, t.overrides);
    EXPECT_EQ(std::to_string(run.ego.lane), t.lane);
    EXPECT_DOUBLE_EQ(run.ego.speed_kmh, std::stod(t.speed_kmh));
  }
  EXPECT_EQ(seen.size(), 4u) << "24 draws should visit all four lane x speed pairs";
  // Deterministic, and without lists the starts are those of the single-lane plan.
  const DatasetPlan again = planDataset(request);
  for (std::size_t i = 0; i < plan.trajectories.size(); ++i)
    EXPECT_EQ(plan.trajectories[i].overrides, again.trajectories[i].overrides);
  DatasetRequest plain = request;
  plain.lanes.clear();
  plain.speeds_kmh.clear();
  const DatasetPlan single = planDataset(plain);
  for (const DatasetTrajectory& t : single.trajectories) {
    EXPECT_TRUE(t.lane.empty());
    EXPECT_EQ(t.overrides.size(), 2u);  // run.seed, ego.start_x_m: as before the lists existed
  }
}

TEST(CosimDataset, BadArgumentsExitNonZeroAndLeaveNothing) {
  const fs::path dir = tempDir("canyon_dataset_bad");
  const fs::path out = dir / "ds.h5";
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"--trajectories 0", "--trajectories 0: allowed [1, 9999]"},
      {"--trajectories 10000", "--trajectories 10000: allowed [1, 9999]"},
      {"--trajectories 4 --test-trajectories 5", "--test-trajectories 5: allowed [0,"},
      {"--trajectories abc", "--trajectories"},
      {"--trajectories 2 --set ego.start_x_m=3", "--start-x-min"},
      {"--trajectories 2 --set run.duration_s=20", "does not fit on lane 3"},
      {"--trajectories 2 --start-x-max 300", "--start-x-max 300.000: allowed [-5.500,"},
      {"--trajectories 2 --lanes 0,9", "ego.lane"},
      {"--trajectories 2 --lanes 0,0", "--lanes '0,0': '0' appears twice"},
      {"--trajectories 2 --speeds 30,fast", "--speeds '30,fast': 'fast' is not a number"},
      {"--trajectories 2 --lanes 1 --set ego.lane=2", "--set ego.lane together with --lanes"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const fs::path err = dir / "err";
    const std::string cmd = std::string(COSIM_EXECUTABLE) + " dataset --config " + kIni + " " +
                            c.args + " --out " + out.string() + " >/dev/null 2>" + err.string();
    const int rc = std::system(cmd.c_str());
    EXPECT_NE(rc, 0);
    const std::string msg = slurp(err);
    EXPECT_NE(msg.find(c.message), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out.string() + ".partial"));
    EXPECT_FALSE(fs::exists(out.string() + ".partial.d"));
  }
}

TEST(CosimDataset, AFailedTrajectoryFailsTheDatasetWithItsReason) {
  const fs::path dir = tempDir("canyon_dataset_fail");
  const fs::path out = dir / "ds.h5";
  // The configuration loads (the file exists; the plausible region given, so the load does not
  // read the buildings), but every run fails when it reads the scene.
  const fs::path buildings = dir / "broken.poly.xml";
  std::ofstream(buildings) << "<additional><poly id=\"b\" shape=\"oops\"";
  const fs::path err = dir / "err";
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " dataset --config " + kIni +
                          " --trajectories 2 --jobs 2 --set run.duration_s=0.05"
                          " --set tracker.plausible_region_m=-23,-90,241,70"
                          " --set scenario.buildings_file=" +
                          buildings.string() + " --out " + out.string() + " >/dev/null 2>" +
                          err.string();
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string msg = slurp(err);
  EXPECT_NE(msg.find("trajectory 0000 (seed "), std::string::npos) << msg;
  EXPECT_NE(msg.find("trajectory 0001 (seed "), std::string::npos) << msg;
  EXPECT_NE(msg.find("broken.poly.xml"), std::string::npos) << msg;  // the worker's reason
  EXPECT_NE(msg.find("not written"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

}  // namespace
}  // namespace canyon::cosim
