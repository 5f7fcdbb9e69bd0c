// `cosim trace --compare` on the authors' ds1: the files, the sampling, the authors' column
// against the export's own statistics, and the refusals (existing output, bad options).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "channel/sources/AuthorsRaytraceSource.h"
#include "cosim/calibration/ChannelStatistics.h"
#include "tests/cosim/ScratchDirTest.h"
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {

const std::string kDs1 = CANYON_DATA_DIR "/authors_raytrace/ds1";
const std::string kIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";

using TraceCompare = testing::ScratchDirTest;
using testing::slurp;

int run(const std::string& args, const std::filesystem::path& log) {
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " trace --config " + kIni + " " + args +
                          " >" + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST_F(TraceCompare, WritesTheTablesAndTheAuthorsColumnIsTheExportsStatistics) {
  const std::filesystem::path out = dir_ / "cmp";
  ASSERT_EQ(run("--compare " + kDs1 + " --every 30 --out " + out.string(), dir_ / "log"), 0)
      << slurp(dir_ / "log");
  // Snapshots 0, 30, ..., 180 of 190: 7 x 4 array-snapshots, each ours and theirs.
  EXPECT_EQ(lines(slurp(out / "samples.csv")).size(), 1u + 7 * 4 * 2);
  const std::vector<std::string> csv = lines(slurp(out / "comparison.csv"));
  ASSERT_EQ(csv.size(), 1u + 7 * 5);  // 7 statistics pooled, then per array
  EXPECT_NE(slurp(out / "comparison.md").find("7 snapshots x 4 arrays"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out / "config.ini"));

  // The authors' medians from the export directly.
  const channel::AuthorsRaytraceSource ds1(kDs1);
  std::vector<ChannelStatistics> theirs;
  for (int k = 0; k < ds1.numSnapshots(); k += 30)
    for (const auto& array_paths : ds1.pathsAt(k)) theirs.push_back(channelStatistics(array_paths));
  const ChannelStatisticsMedians m = medianStatistics(theirs);
  // Row 3 (0 = header): the RMS delay spread, "name",ours,authors,...
  std::istringstream row(csv[4]);
  std::string name, ours, authors;
  std::getline(row, name, ',');
  std::getline(row, ours, ',');
  std::getline(row, authors, ',');
  EXPECT_NE(name.find("RMS delay spread"), std::string::npos) << csv[4];
  EXPECT_NEAR(std::stod(authors), m.rms_delay_spread_s * 1e9, 1e-4) << csv[4];
  EXPECT_GT(std::stod(ours), 0.0);
}

TEST_F(TraceCompare, RefusesAnExistingResultAndBadOptions) {
  const std::filesystem::path out = dir_ / "cmp";
  ASSERT_EQ(run("--compare " + kDs1 + " --every 60 --out " + out.string(), dir_ / "log"), 0)
      << slurp(dir_ / "log");
  const std::string before = slurp(out / "samples.csv");
  EXPECT_NE(run("--compare " + kDs1 + " --every 95 --out " + out.string(), dir_ / "log2"), 0);
  EXPECT_NE(slurp(dir_ / "log2").find("--overwrite"), std::string::npos) << slurp(dir_ / "log2");
  EXPECT_EQ(slurp(out / "samples.csv"), before);
  ASSERT_EQ(
      run("--compare " + kDs1 + " --every 95 --overwrite --out " + out.string(), dir_ / "log3"), 0)
      << slurp(dir_ / "log3");
  EXPECT_EQ(lines(slurp(out / "samples.csv")).size(), 1u + 2 * 4 * 2);  // snapshots 0, 95

  EXPECT_NE(run("--compare " + kDs1 + " --every 0", dir_ / "log4"), 0);
  EXPECT_NE(slurp(dir_ / "log4").find("--every 0"), std::string::npos) << slurp(dir_ / "log4");
  EXPECT_NE(run("--compare " + kDs1 + " --at 0,0,0", dir_ / "log5"), 0);
  EXPECT_NE(slurp(dir_ / "log5").find("exclude"), std::string::npos) << slurp(dir_ / "log5");
  EXPECT_NE(run("--compare " + (dir_ / "missing").string(), dir_ / "log6"), 0);
  EXPECT_NE(slurp(dir_ / "log6").find("missing"), std::string::npos) << slurp(dir_ / "log6");
}

}  // namespace
}  // namespace canyon::cosim
