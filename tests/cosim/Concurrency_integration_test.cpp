// Two real `cosim run` processes started at once into one --out: neither result is lost. The
// first to commit takes the name; the other exits 4 naming the folder and keeps its records
// under the name it prints (`<out>.conflict-<pid>`). The same with --overwrite of an earlier
// result: it is replaced once, by one of them.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "cosim/jobs/Subprocess.h"
#include "cosim/records/RunDirectory.h"
#include "tests/cosim/ScratchDirTest.h"
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {
namespace fs = std::filesystem;
using testing::slurp;

const std::string kCosim = COSIM_EXECUTABLE;
const std::string kIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";

struct Finished {
  int status = -1;
  std::string log;
  std::string seed;
};

class Concurrency : public testing::ScratchDirTest {
 protected:
  /// Starts one `cosim run` per seed at once into `out`, waits for all.
  std::vector<Finished> runTogether(const fs::path& out, const std::vector<std::string>& seeds,
                                    bool overwrite) {
    std::vector<pid_t> pids;
    for (const std::string& seed : seeds) {
      std::vector<std::string> args = {kCosim,     "run",
                                       "--config", kIni,
                                       "--set",    "run.duration_s=0.3",
                                       "--set",    "run.seed=" + seed,
                                       "--out",    out.string()};
      if (overwrite) args.push_back("--overwrite");
      pids.push_back(startProcess(ProcessSpec::logged(args, dir_ / ("log_" + seed + ".txt"))));
    }
    std::vector<Finished> done;
    for (std::size_t i = 0; i < seeds.size(); ++i)
      done.push_back({waitProcess(pids[i]), slurp(dir_ / ("log_" + seeds[i] + ".txt")), seeds[i]});
    return done;
  }
  static std::string seedOf(const fs::path& run_dir) {
    std::smatch m;
    const std::string ini = slurp(run_dir / "config.ini");
    return std::regex_search(ini, m, std::regex(R"(\bseed\s*=\s*(\d+))")) ? m[1].str() : "?";
  }
  /// Checks one winner (exit 0, its records at `out`) and one loser (exit 4, a message naming
  /// `out` and the kept folder, its records there); returns the kept folder.
  fs::path expectOneWinnerOneKept(const std::vector<Finished>& done, const fs::path& out) {
    int winners = 0;
    fs::path kept;
    for (const Finished& f : done) {
      if (f.status == 0) {
        ++winners;
        EXPECT_EQ(seedOf(out), f.seed) << "the winner's records are at --out";
        continue;
      }
      EXPECT_EQ(f.status, 4) << f.log;
      EXPECT_NE(f.log.find(out.string() + ": another process committed"), std::string::npos)
          << f.log;
      std::smatch m;
      const std::regex kept_re("kept in (" + out.string() + R"(\.conflict-\d+))");
      EXPECT_TRUE(std::regex_search(f.log, m, kept_re)) << f.log;
      if (m.size() > 1) {
        kept = m[1].str();
        EXPECT_TRUE(isCompleteRunDirectory(kept)) << kept;
        EXPECT_EQ(seedOf(kept), f.seed) << "the loser's own records are kept";
      }
    }
    EXPECT_EQ(winners, 1) << "exactly one exit status 0";
    EXPECT_TRUE(isCompleteRunDirectory(out));
    return kept;
  }
};

TEST_F(Concurrency, TwoRunsIntoOneNewOutBothKeepTheirRecords) {
  const fs::path out = dir_ / "run";
  const std::vector<Finished> done = runTogether(out, {"1", "5"}, false);
  const fs::path kept = expectOneWinnerOneKept(done, out);
  EXPECT_FALSE(kept.empty());
  // Nothing else is left beside them: no staging directory, no .old.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_))
    if (e.path().extension() != ".txt") names.push_back(e.path().filename().string());
  EXPECT_EQ(names.size(), 2u) << (names.empty() ? "" : names.back());
}

TEST_F(Concurrency, TwoOverwritesOfOneResultReplaceItOnceAndKeepTheOther) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(runTogether(out, {"9"}, false).front().status, 0);
  const std::vector<Finished> done = runTogether(out, {"1", "5"}, true);
  expectOneWinnerOneKept(done, out);
  EXPECT_NE(seedOf(out), "9") << "the earlier result was replaced";
}

}  // namespace
}  // namespace canyon::cosim
