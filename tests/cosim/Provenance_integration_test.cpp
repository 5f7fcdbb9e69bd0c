// `cosim --version`, and the same facts in a run's summary.json and records.h5 and in what
// `cosim report` prints.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "cosim/jobs/Subprocess.h"
#include "cosim/records/OrderedJsonFile.h"
#include "tests/cosim/ScratchDirTest.h"
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {
namespace fs = std::filesystem;
using testing::slurp;

const std::string kCosim = COSIM_EXECUTABLE;
const std::string kIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";

class ProvenanceRun : public testing::ScratchDirTest {
 protected:
  int cosim(const std::vector<std::string>& args, std::string* out) {
    std::vector<std::string> argv = {kCosim};
    argv.insert(argv.end(), args.begin(), args.end());
    const fs::path log = dir_ / "log.txt";
    const int status = runProcess(ProcessSpec::logged(argv, log));
    *out = slurp(log);
    return status;
  }
};

TEST_F(ProvenanceRun, VersionSummaryRecordsAndReportAgree) {
  std::string version;
  ASSERT_EQ(cosim({"--version"}, &version), 0) << version;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(version, m, std::regex(R"(source:\s+(\S+) \(commit (\S+)\))")))
      << version;
  const std::string describe = m[1].str(), commit = m[2].str();
  for (const char* needle : {"cosim (canyon-cosim) ",
                             "build type:", "compiler:", "instruction set: x86-64", "this CPU:"})
    EXPECT_NE(version.find(needle), std::string::npos) << version;

  const fs::path run = dir_ / "run";
  std::string out;
  ASSERT_EQ(
      cosim({"run", "--config", kIni, "--set", "run.duration_s=0.1", "--out", run.string()}, &out),
      0)
      << out;
  const nlohmann::ordered_json summary = readJsonFile(run / "summary.json");
  ASSERT_TRUE(summary.contains("provenance")) << summary.dump();
  EXPECT_EQ(summary["provenance"]["git_describe"], describe);
  EXPECT_EQ(summary["provenance"]["git_commit"], commit);
  const std::string h5 = slurp(run / "records.h5");
  EXPECT_NE(h5.find("provenance_git_describe"), std::string::npos);
  EXPECT_NE(h5.find(commit), std::string::npos);

  ASSERT_EQ(cosim({"report", run.string()}, &out), 0) << out;
  EXPECT_NE(out.find("provenance: this run: cosim "), std::string::npos) << out;
  EXPECT_NE(out.find(describe), std::string::npos) << out;
  EXPECT_NE(slurp(run / "report.md").find(commit), std::string::npos);
}

}  // namespace
}  // namespace canyon::cosim
