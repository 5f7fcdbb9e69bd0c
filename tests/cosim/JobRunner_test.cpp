// JobRunner with /bin/sh scripts as workers: success, failure messages, skipping finished
// jobs, the parallelism limit, stale staging directories and stopping on SIGTERM.
#include "cosim/jobs/JobRunner.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cosim/records/OutputCommit.h"
#include "cosim/records/RunDirectory.h"
#include "tests/cosim/ScratchDirTest.h"

namespace canyon::cosim {
namespace {

namespace fs = std::filesystem;

class JobRunnerTest : public testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    options_.executable = "/bin/sh";
  }

  /// A job running `script` under sh; `result` is its result directory (inside dir_).
  Job shJob(const std::string& id, const std::string& script, const std::string& result = "") {
    Job j;
    j.id = id;
    j.args = {"-c", script};
    if (!result.empty()) j.result_dir = dir_ / result;
    return j;
  }

  /// Shell commands that commit `dir` as RunDirectory does (a marker listing one file).
  static std::string commitScript(const fs::path& dir) {
    const std::string d = "'" + dir.string() + "'";
    return "mkdir " + d + " && printf abc > " + d + "/f && printf '" +
           "canyon-cosim output directory: file size_bytes\\nf 3\\n' > " + d + "/.cosim-run";
  }

  JobRunnerOptions options_;
};

TEST_F(JobRunnerTest, SuccessfulJobsWriteTheirResults) {
  std::vector<Job> jobs;
  for (int i = 0; i < 4; ++i) {
    const std::string r = (dir_ / ("r" + std::to_string(i))).string();
    jobs.push_back(shJob("j" + std::to_string(i), commitScript(r), "r" + std::to_string(i)));
  }
  options_.jobs = 2;
  const std::vector<JobOutcome> out = runJobs(jobs, options_);
  ASSERT_EQ(out.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(out[i].id, "j" + std::to_string(i));
    EXPECT_TRUE(out[i].ok) << out[i].message;
    EXPECT_FALSE(out[i].skipped);
    EXPECT_EQ(out[i].exit_code, 0);
    EXPECT_TRUE(fs::is_directory(dir_ / ("r" + std::to_string(i))));
  }
}

TEST_F(JobRunnerTest, FailureKeepsTheLastStderrLinesAndTheOthersGoOn) {
  std::vector<Job> jobs = {
      shJob("bad",
            "echo noise on stdout; for i in 1 2 3 4 5 6 7 8; do echo line$i >&2; done; "
            "echo 'cosim run: configuration error: ego.lane: allowed 0..3' >&2; exit 2"),
      shJob("good", commitScript(dir_ / "good"), "good"),
      shJob("no_result", "true", "never_written"), shJob("killed", "kill -9 $$")};
  options_.jobs = 1;
  options_.message_lines = 3;
  const std::vector<JobOutcome> out = runJobs(jobs, options_);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_FALSE(out[0].ok);
  EXPECT_EQ(out[0].exit_code, 2);
  EXPECT_NE(out[0].message.find("ego.lane: allowed 0..3"), std::string::npos) << out[0].message;
  EXPECT_NE(out[0].message.find("line8"), std::string::npos) << out[0].message;
  EXPECT_EQ(out[0].message.find("line6"), std::string::npos) << "only the last 3 lines";
  EXPECT_EQ(out[0].message.find("stdout"), std::string::npos) << "stdout is not the message";
  EXPECT_TRUE(out[1].ok) << out[1].message;
  EXPECT_FALSE(out[2].ok) << "exit 0 without a result is a failure";
  EXPECT_NE(out[2].message.find("never_written"), std::string::npos) << out[2].message;
  EXPECT_FALSE(out[3].ok);
  EXPECT_EQ(out[3].exit_code, 128 + SIGKILL);
  EXPECT_NE(out[3].message.find("SIGKILL"), std::string::npos) << out[3].message;
}

TEST_F(JobRunnerTest, AWorkerThatLostTheCommitRaceCountsAsDoneWhenTheResultIsThere) {
  // Exit 4 (OutputConflict): another worker of the job committed first. Done when the result
  // is complete, a failure when it is not.
  std::vector<Job> jobs = {shJob("raced", commitScript(dir_ / "raced") + " && exit 4", "raced"),
                           shJob("lost", "exit 4", "lost")};
  const std::vector<JobOutcome> out = runJobs(jobs, options_);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[0].ok) << out[0].message;
  EXPECT_FALSE(out[1].ok) << "no result: a failure";
  EXPECT_EQ(out[1].exit_code, kExitOutputConflict);
}

TEST_F(JobRunnerTest, FinishedJobsAreSkipped) {
  ASSERT_EQ(std::system(commitScript(dir_ / "done").c_str()), 0);
  const fs::path marker = dir_ / "ran";
  std::vector<Job> jobs = {shJob("done", "touch '" + marker.string() + "'", "done")};
  const std::vector<JobOutcome> out = runJobs(jobs, options_);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].ok);
  EXPECT_TRUE(out[0].skipped);
  EXPECT_FALSE(fs::exists(marker)) << "a finished job must not run again";
}

TEST_F(JobRunnerTest, IncompleteJobFoldersAreRerun) {
  // A folder without the marker, and one whose listed file lost bytes.
  fs::create_directories(dir_ / "unmarked");
  ASSERT_EQ(std::system(commitScript(dir_ / "truncated").c_str()), 0);
  { std::ofstream(dir_ / "truncated" / "f") << "a"; }
  std::vector<Job> jobs;
  for (const char* id : {"unmarked", "truncated"})
    jobs.push_back(
        shJob(id, "rm -rf '" + (dir_ / id).string() + "' && " + commitScript(dir_ / id), id));
  const std::vector<JobOutcome> out = runJobs(jobs, options_);
  for (const JobOutcome& o : out) {
    EXPECT_TRUE(o.ok) << o.id << ": " << o.message;
    EXPECT_FALSE(o.skipped) << o.id << " is incomplete and must run again";
  }
  EXPECT_TRUE(isCompleteRunDirectory(dir_ / "truncated"));
}

TEST_F(JobRunnerTest, NeverMoreWorkersThanTheLimit) {
  // Each job registers itself in a directory while it runs; the peak count is recorded.
  const fs::path active = dir_ / "active";
  const fs::path peak = dir_ / "peak";
  fs::create_directories(active);
  fs::create_directories(peak);
  std::vector<Job> jobs;
  for (int i = 0; i < 6; ++i) {
    const std::string id = "p" + std::to_string(i);
    const std::string script = "touch '" + (active / id).string() + "'; sleep 0.3; n=$(ls '" +
                               active.string() + "' | wc -l); touch '" + (peak / id).string() +
                               ".'$n; rm '" + (active / id).string() + "'";
    jobs.push_back(shJob(id, script));
  }
  options_.jobs = 2;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<JobOutcome> out = runJobs(jobs, options_);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const JobOutcome& o : out) EXPECT_TRUE(o.ok) << o.id << ": " << o.message;
  int max_seen = 0;
  for (const auto& e : fs::directory_iterator(peak)) {
    const std::string name = e.path().filename().string();
    max_seen = std::max(max_seen, std::stoi(name.substr(name.find('.') + 1)));
  }
  EXPECT_LE(max_seen, 2);
  EXPECT_EQ(max_seen, 2) << "two workers should have overlapped";
  // Six 0.3 s jobs, at most two at a time: at least 0.9 s (the overlap is checked above; an
  // upper bound would make the test depend on the machine's load).
  EXPECT_GT(s, 0.85);
}

TEST_F(JobRunnerTest, LogDirKeepsStdoutAndStderr) {
  options_.log_dir = dir_ / "logs";
  std::vector<Job> jobs = {shJob("a/b", "echo out; echo err >&2")};
  const std::vector<JobOutcome> out = runJobs(jobs, options_);
  ASSERT_TRUE(out[0].ok);
  std::ifstream o(dir_ / "logs" / "a_b.out"), e(dir_ / "logs" / "a_b.err");
  std::string line;
  ASSERT_TRUE(std::getline(o, line));
  EXPECT_EQ(line, "out");
  ASSERT_TRUE(std::getline(e, line));
  EXPECT_EQ(line, "err");
}

TEST_F(JobRunnerTest, WorkersShareTheCoresThroughOmpNumThreads) {
  // N workers on C cores: OMP_NUM_THREADS = C / N (at least 1) unless the environment has it.
  options_.log_dir = dir_ / "logs";
  options_.jobs = 2;
  const std::vector<Job> jobs = {shJob("env", "echo \"$OMP_NUM_THREADS\"")};
  const char* old = std::getenv("OMP_NUM_THREADS");
  const std::string saved = old ? old : "";
  unsetenv("OMP_NUM_THREADS");
  ASSERT_TRUE(runJobs(jobs, options_)[0].ok);
  std::string line;
  {
    std::ifstream o(dir_ / "logs" / "env.out");
    ASSERT_TRUE(std::getline(o, line));
  }
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  EXPECT_EQ(line, std::to_string(std::max(1, cores / 2)));
  setenv("OMP_NUM_THREADS", "7", 1);  // the user's choice wins
  ASSERT_TRUE(runJobs(jobs, options_)[0].ok);
  {
    std::ifstream o(dir_ / "logs" / "env.out");
    ASSERT_TRUE(std::getline(o, line));
  }
  EXPECT_EQ(line, "7");
  if (old) {
    setenv("OMP_NUM_THREADS", saved.c_str(), 1);
  } else {
    unsetenv("OMP_NUM_THREADS");
  }
}

TEST_F(JobRunnerTest, ProgressLineIsRedrawnAndCountsFailedJobsApart) {
  std::ostringstream progress;
  options_.progress = &progress;
  options_.progress_terminal = true;
  std::vector<Job> jobs = {shJob("x", "true"), shJob("y", "exit 1")};
  runJobs(jobs, options_);
  const std::string text = progress.str();
  EXPECT_NE(text.find('\r'), std::string::npos);
  EXPECT_NE(text.find("2/2 finished: 1 ok, 1 failed, 0 skipped"), std::string::npos) << text;
  EXPECT_NE(text.find("job y failed (exit 1)"), std::string::npos) << text;
}

TEST_F(JobRunnerTest, ProgressForALogIsPlainLinesWithAnEtaAfterTheFirstJob) {
  std::ostringstream progress;
  options_.progress = &progress;
  options_.progress_terminal = false;
  options_.jobs = 1;
  std::vector<Job> jobs = {shJob("a", "sleep 0.2"), shJob("b", "sleep 0.2")};
  runJobs(jobs, options_);
  const std::string text = progress.str();
  EXPECT_EQ(text.find('\r'), std::string::npos) << text;
  EXPECT_NE(text.find("0/2 finished: 0 ok, 0 failed, 0 skipped; 0 running, 0s, ETA after the "
                      "first job\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("1/2 finished: 1 ok, 0 failed, 0 skipped;"), std::string::npos) << text;
  EXPECT_NE(text.find(", ETA 0s\n"), std::string::npos) << text;
  EXPECT_NE(text.find("2/2 finished: 2 ok"), std::string::npos) << text;
}

TEST_F(JobRunnerTest, DuplicateIdsAndBadOptionsAreRejected) {
  std::vector<Job> jobs = {shJob("same", "true"), shJob("same", "true")};
  EXPECT_THROW(runJobs(jobs, options_), std::runtime_error);
  options_.jobs = -1;
  EXPECT_THROW(runJobs({}, options_), std::invalid_argument);
}

TEST_F(JobRunnerTest, StaleStagingOfADeadWriterIsRemoved) {
  const fs::path target = dir_ / "run";
  // What RunDirectory stages for `target` in this (live) process...
  {
    RunDirectory live(target);
    ASSERT_TRUE(fs::is_directory(live.file("")));
    EXPECT_EQ(removeStaleStaging(target), 0) << "a live writer's staging stays";
    EXPECT_TRUE(fs::is_directory(live.file("")));
    // ... and the same name with the pid of a process that has exited.
    pid_t dead = ::fork();
    if (dead == 0) ::_exit(0);
    int status = 0;
    ::waitpid(dead, &status, 0);
    std::string name = live.file("").parent_path().filename().string();
    name = name.substr(0, name.rfind('-') + 1) + std::to_string(dead);
    fs::create_directories(dir_ / name / "sub");
    fs::create_directories(dir_ / (name + ".old"));
    fs::create_directories(dir_ / ".other.partial-1");  // another target's: untouched
    EXPECT_EQ(removeStaleStaging(target), 2);
    EXPECT_FALSE(fs::exists(dir_ / name));
    EXPECT_TRUE(fs::exists(dir_ / ".other.partial-1"));
    EXPECT_TRUE(fs::is_directory(live.file("")));
  }
}

TEST_F(JobRunnerTest, SigtermStopsTheWorkersAndMarksTheRestInterrupted) {
  std::vector<Job> jobs;
  for (int i = 0; i < 4; ++i)
    jobs.push_back(shJob("s" + std::to_string(i), "exec sleep 20", "never" + std::to_string(i)));
  options_.jobs = 2;
  std::thread killer([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(::getpid(), SIGTERM);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<JobOutcome> out = runJobs(jobs, options_);
  killer.join();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 5.0) << "the workers should have been stopped";
  for (const JobOutcome& o : out) {
    EXPECT_FALSE(o.ok);
    EXPECT_TRUE(o.interrupted) << o.id;
  }
  EXPECT_NE(out[3].message.find("not started"), std::string::npos) << out[3].message;
}

}  // namespace
}  // namespace canyon::cosim
