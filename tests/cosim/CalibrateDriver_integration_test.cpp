// `cosim calibrate-driver` on the authors' ds1 and on a run directory of our own: the fit's files,
// a fitted driver the configuration accepts, and clear errors that leave nothing behind.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "cosim/config/CosimConfig.h"
#include "tests/cosim/ScratchDirTest.h"
#include "tests/cosim/TextFile.h"

namespace canyon::cosim {
namespace {

const std::string kIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";
const std::string kDs1 = CANYON_DATA_DIR "/authors_raytrace/ds1";

using canyon::cosim::testing::slurp;

class CalibrateDriver : public testing::ScratchDirTest {
 protected:
  int cosim(const std::string& args) {
    const std::string cmd =
        std::string(COSIM_EXECUTABLE) + " " + args + " > " + (dir_ / "log").string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
};

TEST_F(CalibrateDriver, FitsDs1AndValidatesInTheCoSimulation) {
  const std::filesystem::path out = dir_ / "fit";
  ASSERT_EQ(cosim("calibrate-driver --dir " + kDs1 + " --out " + out.string() +
                  " --fit-seeds 8 --validation-seeds 1 --set driver.profile=smooth --no-plot"),
            0)
      << slurp(dir_ / "log");
  for (const char* f : {"fit.json", "fitted.ini", "table.md", "spectrum.csv", "series.csv"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  const std::string table = slurp(out / "table.md");
  EXPECT_NE(table.find("cosim, fitted (1 seeds)"), std::string::npos) << table;
  EXPECT_NE(table.find("heading change per step p50"), std::string::npos) << table;
  // The fitted driver is a valid [driver] section: load it over the default scenario.
  std::string ini = slurp(kIni);
  const std::string fitted = slurp(out / "fitted.ini");
  ini.replace(ini.find("[driver]"), 8, fitted.substr(fitted.find("[driver]")));
  std::filesystem::copy(CANYON_SOURCE_DIR "/scenarios/urban_canyon", dir_ / "scenario");
  std::ofstream(dir_ / "scenario" / "fitted.ini") << ini;
  const CosimConfig c = loadCosimConfig(
      (dir_ / "scenario" / "fitted.ini").string(),
      {"tracker.vochat_model=", "tracker.vpchat_model=", "tracker.orientation=none"});
  // ds1 jitters step to step: far more control noise than the smooth driver's 0.04.
  EXPECT_GT(c.driver.control_noise_sd, 0.2);
  EXPECT_NE(slurp(out / "fit.json").find("\"driver.control_noise_sd\""), std::string::npos);
}

TEST_F(CalibrateDriver, ReadsOurOwnRunDirectories) {
  ASSERT_EQ(cosim("run --config " + kIni + " --set run.duration_s=1.5 --set tracker.enabled=false" +
                  " --out " + (dir_ / "run").string()),
            0)
      << slurp(dir_ / "log");
  ASSERT_EQ(cosim("calibrate-driver --dir " + (dir_ / "run").string() + " --out " +
                  (dir_ / "fit").string() + " --fit-seeds 4 --validation-seeds 0 --no-plot"),
            0)
      << slurp(dir_ / "log");
  EXPECT_NE(slurp(dir_ / "fit" / "table.md").find("recorded (1)"), std::string::npos);
}

TEST_F(CalibrateDriver, BadInputNamesItAndWritesNothing) {
  std::filesystem::create_directories(dir_ / "empty");
  EXPECT_EQ(cosim("calibrate-driver --dir " + (dir_ / "empty").string() + " --out " +
                  (dir_ / "fit").string()),
            1);
  EXPECT_NE(slurp(dir_ / "log").find((dir_ / "empty").string()), std::string::npos)
      << slurp(dir_ / "log");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "fit"));
  EXPECT_NE(cosim("calibrate-driver --out " + (dir_ / "fit").string()), 0);
  EXPECT_NE(slurp(dir_ / "log").find("--dir"), std::string::npos) << slurp(dir_ / "log");
  EXPECT_EQ(cosim("calibrate-driver --dir " + kDs1 + " --out " + (dir_ / "fit").string() +
                  " --fit-seeds 0"),
            2);
  EXPECT_NE(slurp(dir_ / "log").find("--fit-seeds"), std::string::npos) << slurp(dir_ / "log");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "fit"));
}

}  // namespace
}  // namespace canyon::cosim
