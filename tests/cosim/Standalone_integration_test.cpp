// The project stands alone and never loses data, checked on the `cosim` executable: nothing
// refers outside the repository, `--out` never destroys a user's files, bad input exits 2 before
// anything is written, records are byte-identical for a seed, a full disk or a signal leaves
// nothing behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cosim/jobs/Subprocess.h"
#include "tests/cosim/ScratchDirTest.h"
#include "tests/cosim/TextFile.h"

namespace {
namespace fs = std::filesystem;

const std::string kCosim = COSIM_EXECUTABLE;
const std::string kIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";
// A short closed loop: 30 steps of the default scenario.
const std::string kShort = " --set run.duration_s=0.3";

using canyon::cosim::testing::slurp;

/// Runs `cmd` through sh with stdout and stderr to files; returns the exit status.
struct Ran {
  int status = -1;
  std::string err;
};
Ran sh(const std::string& cmd, const fs::path& scratch) {
  const fs::path err = scratch / "stderr.txt";
  const int s = std::system((cmd + " >/dev/null 2>" + err.string()).c_str());
  return {WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s), slurp(err)};
}

class Standalone : public canyon::cosim::testing::ScratchDirTest {
 protected:
  Ran run(const std::string& args) { return sh(kCosim + " " + args, dir_); }
  /// Entries of `d` other than the scratch stderr file.
  std::vector<std::string> entries(const fs::path& d) const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().filename() != "stderr.txt") out.push_back(e.path().filename().string());
    return out;
  }
  /// Starts the default run into `out` (inside dir_) and returns its pid once its staging
  /// directory exists (-1, the child killed, if it never appears).
  pid_t startDefaultRun(const fs::path& out) const {
    using canyon::cosim::ProcessSpec;
    const pid_t pid = canyon::cosim::startProcess(
        ProcessSpec({kCosim, "run", "--config", kIni, "--out", out.string()}));
    for (int i = 0; i < 600; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (!entries(dir_).empty()) return pid;
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    return -1;
  }
};

TEST_F(Standalone, NoTrackedFileRefersToTheWorkplaceOutsideTheRepository) {
  const fs::path src = CANYON_SOURCE_DIR;
  const std::string needle = std::string("..") + "/" + "shared";  // not spelled out here
  std::vector<fs::path> files;
  if (fs::exists(src / ".git")) {
    const fs::path list = dir_ / "files.txt";
    ASSERT_EQ(std::system(("git -C '" + src.string() + "' ls-files > " + list.string()).c_str()),
              0);
    std::ifstream in(list);
    for (std::string f; std::getline(in, f);) files.push_back(src / f);
  } else {
    for (auto it = fs::recursive_directory_iterator(src); it != fs::recursive_directory_iterator();
         ++it) {
      const std::string name = it->path().filename().string();
      if (it->is_directory() && (name.rfind("build", 0) == 0 || name == ".git" || name == "runs"))
        it.disable_recursion_pending();
      else if (it->is_regular_file())
        files.push_back(it->path());
    }
  }
  ASSERT_GT(files.size(), 50u);
  std::vector<std::string> offenders;
  for (const fs::path& f : files)
    if (slurp(f).find(needle) != std::string::npos) offenders.push_back(f.string());
  EXPECT_TRUE(offenders.empty()) << offenders.size() << " files, first: " << offenders.front();
}

TEST_F(Standalone, OutAtAUsersDirectoryExits2AndTheFileSurvives) {
  const fs::path mine = dir_ / "mine";
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "mine";
  const Ran r = run("run --config " + kIni + kShort + " --out " + mine.string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("was not written by cosim"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(mine / "notes.txt"), "mine");
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"mine"});
  // The scenario folder itself is refused the same way.
  const Ran s =
      run("run --config " + kIni + kShort + " --out " + fs::path(kIni).parent_path().string());
  EXPECT_EQ(s.status, 2) << s.err;
  EXPECT_TRUE(fs::exists(kIni));
}

TEST_F(Standalone, AnEarlierRunIsReplacedOnlyWithOverwrite) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(run("run --config " + kIni + kShort + " --out " + out.string()).status, 0);
  const Ran again = run("run --config " + kIni + kShort + " --out " + out.string());
  EXPECT_EQ(again.status, 2) << again.err;
  EXPECT_NE(again.err.find("--overwrite"), std::string::npos) << again.err;
  const Ran over = run("run --config " + kIni + kShort + " --overwrite --out " + out.string());
  EXPECT_EQ(over.status, 0) << over.err;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
}

TEST_F(Standalone, SameSeedGivesByteIdenticalRecordsAcrossTime) {
  ASSERT_EQ(run("run --config " + kIni + kShort + " --out " + (dir_ / "a").string()).status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2100));  // HDF5 timestamps have 1 s
  ASSERT_EQ(run("run --config " + kIni + kShort + " --out " + (dir_ / "b").string()).status, 0);
  for (const char* f :
       {"records.h5", "ego.csv", "traffic.csv", "paths.csv", "radio.csv", "tracking.csv"}) {
    const std::string a = slurp(dir_ / "a" / f), b = slurp(dir_ / "b" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between two runs of the same seed";
  }
}

TEST_F(Standalone, BadInputExits2NamingKeyValueAndRangeBeforeAnythingIsWritten) {
  struct Case {
    std::string set, expect;
  };
  for (const Case& c : std::vector<Case>{
           {"ego.start_x_m=-100", "ego.start_x_m = -100: allowed [-10.500, 228.500] m"},
           {"ego.start_x_m=inf", "ego.start_x_m = inf: allowed"},
           {"ego.lane=7", "ego.lane = 7: allowed 0..3"},
           // The default VP-ChAT corrects the fused pose: it needs the fused stage.
           {"tracker.fused=false", "tracker.fused = false, but tracker.vpchat_model"}}) {
    const Ran r =
        run("run --config " + kIni + " --set " + c.set + " --out " + (dir_ / "out").string());
    EXPECT_EQ(r.status, 2) << c.set << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
  }
  const Ran s = run("sweep --config " + kIni + " --lanes 2,9 --out " + (dir_ / "sweep").string());
  EXPECT_EQ(s.status, 2) << s.err;
  EXPECT_NE(s.err.find("ego.lane = 9: allowed 0..3"), std::string::npos) << s.err;
  EXPECT_TRUE(entries(dir_).empty()) << "something was written: " << entries(dir_).front();
}

TEST_F(Standalone, ACorruptedModelExits2) {
  const fs::path model = fs::path(CANYON_SOURCE_DIR) / "results/models/vochat.pt";
  const fs::path bad = dir_ / "vochat_bad.pt";
  fs::copy_file(model, bad);
  {
    // 64 bytes of 0xff (NaN as float) from the middle of the weights.
    std::fstream f(bad, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(bad) / 2));
    const std::string ff(64, '\xff');
    f.write(ff.data(), ff.size());
  }
  const Ran r =
      run("run --config " + kIni + kShort + " --set tracker.vochat_model=" + bad.string() +
          " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("vochat_bad.pt"), std::string::npos) << r.err;
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"vochat_bad.pt"});
}

TEST_F(Standalone, SigtermRemovesTheStagingDirectory) {
  const pid_t pid = startDefaultRun(dir_ / "run");
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping";
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_TRUE(entries(dir_).empty()) << entries(dir_).front();
}

TEST_F(Standalone, AKilledRunsStagingIsRemovedByTheNextRun) {
  const fs::path out = dir_ / "run";
  const pid_t pid = startDefaultRun(out);
  ASSERT_GT(pid, 0);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  ASSERT_FALSE(entries(dir_).empty()) << "SIGKILL cannot clean up";
  ASSERT_EQ(run("run --config " + kIni + kShort + " --out " + out.string()).status, 0);
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"run"});
}

TEST_F(Standalone, ARunOnAFullDiskExitsNonZeroWithoutACrashAndLeavesNothing) {
  const fs::path small = dir_ / "small";
  fs::create_directories(small);
  if (::mount("tmpfs", small.c_str(), "tmpfs", 0, "size=2m") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (not root?)";
  const Ran r = run("run --config " + kIni + " --out " + (small / "run").string());
  const bool empty = fs::is_empty(small);
  ::umount(small.c_str());
  EXPECT_EQ(r.status, 1) << r.err;  // not 128 + SIGSEGV
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
  EXPECT_TRUE(empty) << "something was left on the full file system";
}

}  // namespace

namespace {

TEST_F(Standalone, TheSumoGuiLiveViewRunsByItselfAndClosesWithTheRun) {
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "xvfb-run is not installed (Debian package xvfb)";
  // Without --start sumo-gui would wait for Play and the timeout would end it (exit 124).
  const Ran r = sh("timeout 120 xvfb-run -a " + kCosim + " run --config " + kIni +
                       " --set sumo.backend=libtraci --set sumo.binary=sumo-gui" +
                       " --set run.duration_s=0.2 --set tracker.enabled=false --out " +
                       (dir_ / "live").string(),
                   dir_);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "live" / "summary.json"));
}

TEST_F(Standalone, ExtraArgumentsReachSumo) {
  const Ran r =
      run("run --config " + kIni + kShort +
          " --set 'sumo.extra_args=--no-such-sumo-option 1' --out " + (dir_ / "out").string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("no-such-sumo-option"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

}  // namespace
