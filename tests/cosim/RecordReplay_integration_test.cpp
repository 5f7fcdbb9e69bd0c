// A run's records.h5 holds everything the receiver pipeline reads: replaying it reproduces the
// run's tracking.csv byte for byte, in the closed loop and for an import of the authors'
// channels, in every orientation mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cosim/loop/RecordReplay.h"
#include "cosim/records/TrajectoryFile.h"
#include "tests/cosim/ScratchDirTest.h"
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {

const std::string kIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";
const std::string kDs1 = CANYON_DATA_DIR "/authors_raytrace/ds1";

using canyon::cosim::testing::slurp;

class RecordReplay : public testing::ScratchDirTest {
 protected:
  void cosim(const std::string& args) {
    const std::string cmd = std::string(COSIM_EXECUTABLE) + " " + args + " --out " +
                            (dir_ / "run").string() + " > " + (dir_ / "log").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir_ / "log");
  }
  void expectReplayEqualsTrackingCsv() {
    const std::vector<TrajectoryRecord> records = readTrajectoryFile(dir_ / "run" / "records.h5");
    ASSERT_EQ(records.size(), 1u);
    const std::string run = slurp(dir_ / "run" / "tracking.csv");
    ASSERT_GT(std::count(run.begin(), run.end(), '\n'), 40);
    const std::string replay = replayTrackingCsv(records[0]);
    // Line by line first, for a readable failure; then the whole text.
    std::istringstream a(run), b(replay);
    std::string la, lb;
    for (int line = 1; std::getline(a, la); ++line) {
      ASSERT_TRUE(std::getline(b, lb)) << "replay ends at line " << line;
      ASSERT_EQ(la, lb) << "line " << line;
    }
    EXPECT_EQ(run, replay);
  }
};

TEST_F(RecordReplay, ClosedLoopWithTheNetsAndTheUkf) {
  cosim("run --config " + kIni + " --set run.duration_s=0.6");
  expectReplayEqualsTrackingCsv();
  // The nets ran: VO-ChAT's heading column is filled at the last step (the misspecified
  // bound's columns are NaN there: it is computed every 10 steps).
  const std::string run = slurp(dir_ / "run" / "tracking.csv");
  const std::string last = run.substr(run.rfind('\n', run.size() - 2) + 1);
  const auto fields = [](const std::string& line) {
    std::vector<std::string> f;
    std::istringstream in(line.substr(0, line.find('\n')));
    for (std::string x; std::getline(in, x, ',');) f.push_back(x);
    return f;
  };
  const std::vector<std::string> header = fields(run), row = fields(last);
  const auto column = std::find(header.begin(), header.end(), "vochat_heading_deg");
  ASSERT_NE(column, header.end());
  ASSERT_EQ(row.size(), header.size()) << last;
  EXPECT_NE(row[static_cast<std::size_t>(column - header.begin())], "nan") << last;
  for (std::size_t i = 0; i < header.size(); ++i) {  // nor any other but the bound's
    if (header[i].rfind("lb_", 0) != 0 && header[i].rfind("mcrb_", 0) != 0) {
      EXPECT_NE(row[i], "nan") << header[i] << ": " << last;
    }
  }
  EXPECT_NE(std::find(header.begin(), header.end(), "lb_position_m"), header.end());
}

TEST_F(RecordReplay, ClosedLoopInTheEvaluationModes) {
  cosim("run --config " + kIni + " --set run.duration_s=0.4 --set tracker.orientation=none");
  expectReplayEqualsTrackingCsv();
  std::filesystem::remove_all(dir_ / "run");
  cosim("run --config " + kIni +
        " --set run.duration_s=0.4 --set tracker.orientation=true_for_evaluation");
  expectReplayEqualsTrackingCsv();
}

TEST_F(RecordReplay, ImportOfTheAuthorsChannels) {
  // ds1 has track losses and steps without a fix: the replay must follow those too.
  cosim("import --dir " + kDs1);
  expectReplayEqualsTrackingCsv();
}

}  // namespace
}  // namespace canyon::cosim
