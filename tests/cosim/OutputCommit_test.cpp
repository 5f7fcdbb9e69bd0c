// commitOutput and RunDirectory::commit under concurrency: a commit never replaces what was not
// at the target when its writer started, nor another writer's result, and the writer that
// loses keeps its result under the name OutputConflict gives. Two real processes racing for one
// --out: Concurrency_integration_test.cpp.
#include "cosim/records/OutputCommit.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cosim/records/RunDirectory.h"
#include "tests/cosim/ScratchDirTest.h"

namespace canyon::cosim {
namespace {
namespace fs = std::filesystem;

class OutputCommitTest : public testing::ScratchDirTest {
 protected:
  static void writeText(const fs::path& p, const std::string& text) {
    std::ofstream out(p);
    out << text;
    ASSERT_TRUE(out.good()) << p;
  }
  static std::string readText(const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  /// In a forked child: a RunDirectory of `target` holding `text`, committed once `go_fd` says
  /// so (after `ready_fd` told the parent it exists; -1: at once). The exit status: 0
  /// committed, kExitOutputConflict kept aside, 1 any other failure.
  static int commitInChild(const fs::path& target, const std::string& text, bool overwrite,
                           int ready_fd, int go_fd) {
    try {
      RunDirectory d(target, overwrite);
      writeFileAtomically(d.file("summary.json"), text);
      char c = 'r';
      if (ready_fd >= 0 && ::write(ready_fd, &c, 1) != 1) return 1;
      if (go_fd >= 0 && ::read(go_fd, &c, 1) != 1) return 1;
      d.commit();
      return 0;
    } catch (const OutputConflict&) {
      return kExitOutputConflict;
    } catch (...) {
      return 1;
    }
  }
  /// The conflict name of `target` for this process.
  static fs::path conflictName(const fs::path& target) {
    return target.string() + ".conflict-" + std::to_string(::getpid());
  }
};

TEST_F(OutputCommitTest, RenameNoReplaceRefusesAFileAndANonEmptyDirectory) {
  writeText(dir_ / "a", "a");
  writeText(dir_ / "b", "b");
  std::error_code ec;
  EXPECT_FALSE(renameNoReplace(dir_ / "a", dir_ / "b", ec));
  EXPECT_EQ(ec, std::errc::file_exists);
  EXPECT_EQ(readText(dir_ / "b"), "b");
  fs::create_directories(dir_ / "d1");
  fs::create_directories(dir_ / "d2");
  writeText(dir_ / "d2" / "x", "x");
  writeText(dir_ / "d1" / "y", "y");
  EXPECT_FALSE(renameNoReplace(dir_ / "d1", dir_ / "d2", ec));
  EXPECT_EQ(ec, std::errc::file_exists);
  EXPECT_TRUE(renameNoReplace(dir_ / "a", dir_ / "c", ec)) << ec.message();
  EXPECT_EQ(readText(dir_ / "c"), "a");
  EXPECT_FALSE(fs::exists(dir_ / "a"));
}

TEST_F(OutputCommitTest, ANewTargetIsCommitted) {
  const fs::path target = dir_ / "model.pt";
  const OutputSnapshot before = OutputSnapshot::of(target);
  EXPECT_FALSE(before.existed);
  writeText(stagingPathOf(target), "new");
  commitOutput(stagingPathOf(target), target, before, /*replace=*/false);
  EXPECT_EQ(readText(target), "new");
  EXPECT_EQ(entries(), std::vector<std::string>{"model.pt"});
}

TEST_F(OutputCommitTest, AFileThatAppearedMeanwhileStaysAndOursIsKeptAside) {
  const fs::path target = dir_ / "data.h5";
  const OutputSnapshot before = OutputSnapshot::of(target);
  writeText(target, "theirs");  // another process committed first
  writeText(stagingPathOf(target), "ours");
  for (const bool replace : {false, true}) {
    if (replace) writeText(stagingPathOf(target), "ours again");
    try {
      commitOutput(stagingPathOf(target), target, before, replace);
      ADD_FAILURE() << "no conflict reported (replace " << replace << ")";
    } catch (const OutputConflict& e) {
      EXPECT_EQ(readText(target), "theirs") << "replace " << replace;
      ASSERT_FALSE(e.kept().empty());
      EXPECT_EQ(readText(e.kept()), replace ? "ours again" : "ours");
      EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(e.kept().string()), std::string::npos) << e.what();
    }
  }
  // The second conflict took the next free name.
  EXPECT_TRUE(fs::exists(conflictName(target)));
  EXPECT_TRUE(fs::exists(conflictName(target).string() + "-2"));
  EXPECT_FALSE(fs::exists(stagingPathOf(target)));
}

TEST_F(OutputCommitTest, OverwriteReplacesOnlyTheObjectSeenAtTheStart) {
  const fs::path target = dir_ / "model.pt";
  writeText(target, "old");
  const OutputSnapshot before = OutputSnapshot::of(target);
  // Replaced: the very file seen at the start.
  writeText(stagingPathOf(target), "new");
  commitOutput(stagingPathOf(target), target, before, /*replace=*/true);
  EXPECT_EQ(readText(target), "new");
  EXPECT_EQ(entries(), std::vector<std::string>{"model.pt"}) << "the old one was removed";
  // Not replaced: `target` is now another file than the one `before` saw.
  writeText(stagingPathOf(target), "newer");
  EXPECT_THROW(commitOutput(stagingPathOf(target), target, before, true), OutputConflict);
  EXPECT_EQ(readText(target), "new");
  EXPECT_EQ(readText(conflictName(target)), "newer");
}

TEST_F(OutputCommitTest, AnEmptyDirectoryIsReplacedAFilledOneIsNot) {
  const fs::path target = dir_ / "out";
  fs::create_directories(target);
  const OutputSnapshot before = OutputSnapshot::of(target);
  EXPECT_TRUE(before.empty_directory);
  fs::create_directories(stagingPathOf(target));
  writeText(stagingPathOf(target) / "a.csv", "ours");
  commitOutput(stagingPathOf(target), target, before, false);
  EXPECT_EQ(readText(target / "a.csv"), "ours");
  // Filled meanwhile (by someone else): left alone.
  fs::create_directories(stagingPathOf(target));
  writeText(stagingPathOf(target) / "a.csv", "second");
  EXPECT_THROW(commitOutput(stagingPathOf(target), target, before, false), OutputConflict);
  EXPECT_EQ(readText(target / "a.csv"), "ours");
  EXPECT_EQ(readText(conflictName(target) / "a.csv"), "second");
}

TEST_F(OutputCommitTest, TwoWritersOfOneNewRunDirectoryBothKeepTheirResults) {
  // Two processes (staging directories are per process): both see no target, the child
  // commits first.
  const fs::path target = dir_ / "run";
  RunDirectory first(target);
  writeFileAtomically(first.file("summary.json"), "seed 1");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(commitInChild(target, "seed 5", false, -1, -1));
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  try {
    first.commit();
    ADD_FAILURE() << "the second commit replaced the first";
  } catch (const OutputConflict& e) {
    EXPECT_EQ(e.target(), target);
    EXPECT_EQ(e.kept(), conflictName(target));
  }
  EXPECT_EQ(readText(target / "summary.json"), "seed 5");
  EXPECT_TRUE(isCompleteRunDirectory(target));
  EXPECT_EQ(readText(conflictName(target) / "summary.json"), "seed 1");
  EXPECT_TRUE(isCompleteRunDirectory(conflictName(target)));
  EXPECT_EQ(entries(), (std::vector<std::string>{"run", conflictName(target).filename().string()}));
}

TEST_F(OutputCommitTest, TwoOverwritesOfOneResultReplaceItOnce) {
  const fs::path target = dir_ / "run";
  {
    RunDirectory old(target);
    writeFileAtomically(old.file("summary.json"), "old");
    old.commit();
  }
  // Both writers see the old result; this process commits first, then the child.
  int ready[2], go[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(go), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(commitInChild(target, "b", true, ready[1], go[0]));
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  RunDirectory a(target, /*overwrite=*/true);
  writeFileAtomically(a.file("summary.json"), "a");
  a.commit();
  EXPECT_EQ(readText(target / "summary.json"), "a");
  ASSERT_EQ(::write(go[1], "g", 1), 1);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == kExitOutputConflict)
      << "the child would replace a's result, not the old one: " << status;
  EXPECT_EQ(readText(target / "summary.json"), "a");
  const fs::path kept = target.string() + ".conflict-" + std::to_string(child);
  EXPECT_EQ(readText(kept / "summary.json"), "b");
  EXPECT_EQ(entries().size(), 2u) << "no .old or staging directory left";
  for (int fd : {ready[0], ready[1], go[0], go[1]}) ::close(fd);
}

TEST_F(OutputCommitTest, OverwriteNeedsTheMarkerStillThereAtCommit) {
  const fs::path target = dir_ / "run";
  {
    RunDirectory old(target);
    writeFileAtomically(old.file("summary.json"), "old");
    old.commit();
  }
  RunDirectory d(target, /*overwrite=*/true);
  writeFileAtomically(d.file("summary.json"), "new");
  fs::remove(target / kRunMarkerFile);  // no longer a cosim result: a user's now
  EXPECT_THROW(d.commit(), OutputConflict);
  EXPECT_EQ(readText(target / "summary.json"), "old");
  EXPECT_EQ(readText(conflictName(target) / "summary.json"), "new");
}

}  // namespace
}  // namespace canyon::cosim
