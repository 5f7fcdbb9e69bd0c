// `cosim import` on the authors' ray-traced trajectory (data/authors_raytrace/ds1).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include "tests/cosim/TextFile.h"

namespace {

const std::string kDs1 = CANYON_DATA_DIR "/authors_raytrace/ds1";
const std::string kIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";

using canyon::cosim::testing::slurp;

int countLines(const std::filesystem::path& p) {
  std::ifstream in(p);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

TEST(CosimImport, ReplaysDs1ThroughTheRadioWithTheDefaultScenario) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "canyon_import_ds1";
  std::filesystem::remove_all(out);
  // No --config: the default scenario's radio, arrays and tracker.
  const std::string cmd = std::string(COSIM_EXECUTABLE) +
                          " import --format authors-raytrace --dir " + kDs1 + " --out " +
                          out.string() + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(countLines(out / "ego.csv"), 191);  // header + 190 snapshots
  EXPECT_EQ(countLines(out / "radio.csv"), 1 + 190 * 4);
  EXPECT_EQ(countLines(out / "paths.csv"), 1 + 190 * 4 * 12);
  const std::string summary = slurp(out / "summary.json");
  EXPECT_NE(summary.find("\"steps\": 190"), std::string::npos) << summary;
  // data/authors_raytrace/README.md: LOS always reaches the right array (index 2) and never the
  // left one.
  EXPECT_NE(summary.find("\"right\": 0,"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"left\": 1,"), std::string::npos) << summary;
}

TEST(CosimImport, TruncatedExportFailsNamingTheFileAndLeavesNoOutput) {
  const std::filesystem::path bad = std::filesystem::temp_directory_path() / "canyon_ds1_truncated";
  std::filesystem::remove_all(bad);
  std::filesystem::copy(kDs1, bad);
  for (auto& e : std::filesystem::directory_iterator(bad))
    std::filesystem::permissions(e.path(), std::filesystem::perms::owner_write,
                                 std::filesystem::perm_options::add);
  std::filesystem::resize_file(bad / "Info_selected.txt",
                               std::filesystem::file_size(bad / "Info_selected.txt") / 2);
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "canyon_import_bad";
  std::filesystem::remove_all(out);
  const std::string err = out.string() + ".err";
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " import --config " + kIni + " --dir " +
                          bad.string() + " --out " + out.string() + " 2>" + err;
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string message = slurp(err);
  EXPECT_NE(message.find("Info_selected.txt"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// The receiver's plausible region is the configuration's map: an export whose poses leave it
// (here: a region beside the road) is refused before anything is written, naming the key.
TEST(CosimImport, PosesOutsideThePlausibleRegionAreRefused) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "canyon_import_off";
  std::filesystem::remove_all(out);
  const std::string err = out.string() + ".err";
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " import --dir " + kDs1 + " --out " +
                          out.string() + " --set tracker.plausible_region_m=0,10,200,50 2>" + err;
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string message = slurp(err);
  EXPECT_NE(message.find("tracker.plausible_region_m"), std::string::npos) << message;
  EXPECT_NE(message.find("snapshot 0"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CosimTrace, PrintsTheDocumentedCsvAndAPlot) {
  const std::filesystem::path png = std::filesystem::temp_directory_path() / "canyon_trace.png";
  const std::filesystem::path csv = std::filesystem::temp_directory_path() / "canyon_trace.csv";
  std::filesystem::remove(png);
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " trace --config " + kIni +
                          " --at 130,-1.75,0 --order 1 --plot " + png.string() + " >" +
                          csv.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(csv);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header,
            "array,order,delay_s,power_dbm,phase_deg,aod_az_deg,aod_el_deg,aoa_az_deg,aoa_el_deg,"
            "interactions");
  EXPECT_FALSE(first.empty());
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
}

}  // namespace
