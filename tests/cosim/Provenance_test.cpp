// The build's provenance: its facts, the instruction set from the compiler's macros, the git
// state read by cmake/BuildProvenance.cmake (a clean tree, an edited one, no git at all), and
// the records that carry it.
#include "cosim/records/Provenance.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

#include "cosim/records/TrajectoryFile.h"
#include "tests/cosim/ScratchDirTest.h"
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {
namespace fs = std::filesystem;
using testing::slurp;

class ProvenanceTest : public testing::ScratchDirTest {
 protected:
  /// Runs cmake/BuildProvenance.cmake on `source` and returns the header it writes.
  std::string provenanceHeaderOf(const fs::path& source) const {
    const fs::path out = dir_ / "BuildProvenance.h";
    fs::remove(out);
    const std::string cmd =
        "cmake -DSOURCE_DIR='" + source.string() + "' -DOUTPUT='" + out.string() +
        "' -DTEMPLATE='" CANYON_SOURCE_DIR
        "/cmake/BuildProvenance.h.in' -DVERSION=9.8.7 -DBUILD_TYPE=Release "
        "'-DCOMPILER=GNU 12' '-DFLAGS=-O3 -march=x86-64-v3' -P '" CANYON_SOURCE_DIR
        "/cmake/BuildProvenance.cmake' > '" +
        (dir_ / "cmake.log").string() + "' 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(dir_ / "cmake.log");
    return slurp(out);
  }
  static std::string define(const std::string& header, const std::string& name) {
    std::smatch m;
    return std::regex_search(header, m, std::regex("#define " + name + " \"([^\"]*)\""))
               ? m[1].str()
               : "<missing>";
  }
  int sh(const std::string& cmd) const {
    return std::system(
        ("cd '" + (dir_ / "src").string() + "' && (" + cmd + ") >/dev/null 2>&1").c_str());
  }
};

TEST_F(ProvenanceTest, TheInstructionSetFollowsTheCompilersMacros) {
  const std::string isa = buildProvenance().instruction_set;
  // This test is compiled with the project's flags, like Provenance.cpp.
  const auto has = [&isa](const std::string& name) {
    return (" " + isa + " ").find(" " + name + " ") != std::string::npos;
  };
#if defined(__x86_64__)
  EXPECT_EQ(isa.rfind("x86-64", 0), 0u) << isa;
#endif
#ifdef __SSE2__
  EXPECT_TRUE(has("sse2")) << isa;
#endif
#ifdef __AVX2__
  EXPECT_TRUE(has("avx2")) << isa;
#else
  EXPECT_FALSE(has("avx2")) << isa;
#endif
#ifdef __AVX512F__
  EXPECT_TRUE(has("avx512f")) << isa;
#else
  EXPECT_FALSE(has("avx512f")) << isa;
#endif
#ifdef __FMA__
  EXPECT_TRUE(has("fma")) << isa;
#else
  EXPECT_FALSE(has("fma")) << isa;
#endif
}

TEST_F(ProvenanceTest, TheFactsAreFilledAndConsistent) {
  const BuildProvenance& p = buildProvenance();
  for (const auto& [name, value] : p.fields())
    if (name != "compiler_flags") {
      EXPECT_FALSE(value.empty()) << name;
    }
  EXPECT_TRUE(p.source_dirty == "yes" || p.source_dirty == "no" || p.source_dirty == "unknown");
  EXPECT_EQ(p.source_dirty == "yes",
            p.git_describe.size() > 6 &&
                p.git_describe.compare(p.git_describe.size() - 6, 6, "-dirty") == 0)
      << p.git_describe;
  if (p.source_dirty != "unknown") {
    EXPECT_TRUE(std::regex_match(p.git_commit, std::regex("[0-9a-f]{40}"))) << p.git_commit;
  }
  if (fs::exists(fs::path(CANYON_SOURCE_DIR) / ".git") &&
      std::system("git --version >/dev/null 2>&1") == 0) {
    EXPECT_NE(p.git_describe, "unknown") << "built from a git checkout";
  }
  const std::string v = versionText();
  for (const char* needle :
       {"source:", "build type:", "compiler:", "instruction set:", "this CPU:"})
    EXPECT_NE(v.find(needle), std::string::npos) << v;
  EXPECT_NE(v.find(p.git_describe), std::string::npos) << v;
  EXPECT_EQ(provenanceJson().at("git_commit"), p.git_commit);
  EXPECT_NE(provenanceLine().find("git_describe=" + p.git_describe), std::string::npos);
}

TEST_F(ProvenanceTest, TheScriptSaysDirtyForUncommittedChangesAndUnknownWithoutGit) {
  if (std::system("git --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no git";
  fs::create_directories(dir_ / "src");
  // No repository (a tarball): unknown.
  std::string h = provenanceHeaderOf(dir_ / "src");
  EXPECT_EQ(define(h, "CANYON_PROVENANCE_GIT_DESCRIBE"), "unknown") << h;
  EXPECT_EQ(define(h, "CANYON_PROVENANCE_GIT_DIRTY"), "unknown") << h;
  EXPECT_EQ(define(h, "CANYON_PROVENANCE_VERSION"), "9.8.7") << h;
  EXPECT_EQ(define(h, "CANYON_PROVENANCE_FLAGS"), "-O3 -march=x86-64-v3") << h;
  // A clean commit, then an edit of a tracked file (git's index untouched).
  ASSERT_EQ(sh("git init -q . && echo a > f.txt && git add f.txt && git -c user.name=t -c "
               "user.email=t@t commit -q -m first"),
            0);
  h = provenanceHeaderOf(dir_ / "src");
  const std::string describe = define(h, "CANYON_PROVENANCE_GIT_DESCRIBE");
  EXPECT_TRUE(std::regex_match(describe, std::regex("[0-9a-f]{7,}"))) << h;
  EXPECT_EQ(define(h, "CANYON_PROVENANCE_GIT_DIRTY"), "no") << h;
  EXPECT_TRUE(
      std::regex_match(define(h, "CANYON_PROVENANCE_GIT_COMMIT"), std::regex("[0-9a-f]{40}")));
  ASSERT_EQ(sh("echo b >> f.txt"), 0);
  h = provenanceHeaderOf(dir_ / "src");
  EXPECT_EQ(define(h, "CANYON_PROVENANCE_GIT_DESCRIBE"), describe + "-dirty") << h;
  EXPECT_EQ(define(h, "CANYON_PROVENANCE_GIT_DIRTY"), "yes") << h;
}

TEST_F(ProvenanceTest, RecordsFilesCarryItAsRootAttributes) {
  const fs::path file = dir_ / "records.h5";
  TrajectoryFileWriter w(file, "[run]\nseed = 1\n");
  w.close();
  const std::string bytes = slurp(file);
  for (const auto& [name, value] : buildProvenance().fields()) {
    EXPECT_NE(bytes.find("provenance_" + name), std::string::npos) << name;
    if (!value.empty()) {
      EXPECT_NE(bytes.find(value), std::string::npos) << name << " = " << value;
    }
  }
  EXPECT_NO_THROW(readTrajectoryFile(file)) << "the reader ignores the new attributes";
}

}  // namespace
}  // namespace canyon::cosim
