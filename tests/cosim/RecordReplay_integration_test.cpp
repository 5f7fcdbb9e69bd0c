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
  // The nets ran: VO-ChAT's heading column is filled at the last step.
  const std::string run = slurp(dir_ / "run" / "tracking.csv");
  const std::string last = run.substr(run.rfind('\n', run.size() - 2) + 1);
  EXPECT_EQ(last.find(",nan,"), std::string::npos) << last;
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
