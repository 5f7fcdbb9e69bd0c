#include "cosim/config/ConfigSchema.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cosim/config/CosimConfig.h"

namespace canyon::cosim {
namespace {

std::string writeIni(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string errorOf(const std::string& ini, const std::vector<std::string>& sets = {}) {
  try {
    loadCosimConfig(ini, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const std::string kDefaultIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";

TEST(CosimConfig, DefaultScenarioLoads) {
  const CosimConfig c = loadCosimConfig(kDefaultIni, {});
  EXPECT_DOUBLE_EQ(c.run.dt_s, 0.01);
  EXPECT_EQ(c.ego.lane, 3);
  EXPECT_TRUE(std::filesystem::path(c.scenario.net_file).is_absolute());
  EXPECT_TRUE(std::filesystem::exists(c.scenario.net_file));
  EXPECT_DOUBLE_EQ(c.driver.gain_Ke, 2.0);
}

TEST(CosimConfig, UnknownKeyNamesTheKeyAndTheFile) {
  const std::string ini = writeIni("canyon_unknown.ini", "[run]\nduration_s = 1\nbogus_key = 3\n");
  const std::string err = errorOf(ini);
  EXPECT_NE(err.find("run.bogus_key"), std::string::npos) << err;
  EXPECT_NE(err.find(ini), std::string::npos) << err;
}

TEST(CosimConfig, OutOfRangeNamesTheRange) {
  const std::string err = errorOf(kDefaultIni, {"traffic.truck_share=1.5"});
  EXPECT_NE(err.find("traffic.truck_share"), std::string::npos) << err;
  EXPECT_NE(err.find("[0, 1]"), std::string::npos) << err;
}

TEST(CosimConfig, RejectsMalformedAndNonFiniteNumbers) {
  EXPECT_NE(errorOf(kDefaultIni, {"run.dt_s=abc"}).find("not a number"), std::string::npos);
  EXPECT_NE(errorOf(kDefaultIni, {"run.dt_s=nan"}).find("run.dt_s"), std::string::npos);
  EXPECT_NE(errorOf(kDefaultIni, {"ego.lane=2.5"}).find("not an integer"), std::string::npos);
  EXPECT_NE(errorOf(kDefaultIni, {"sumo.backend=carla"}).find("libsumo, libtraci"),
            std::string::npos);
  EXPECT_NE(errorOf(kDefaultIni, {"nosuch.key=1"}).find("unknown key"), std::string::npos);
  EXPECT_NE(errorOf("/nonexistent/dir/x.ini").find("cannot open"), std::string::npos);
}

TEST(CosimConfig, OverridesWinOverTheFile) {
  const CosimConfig c = loadCosimConfig(kDefaultIni, {"run.seed=42", "ego.speed_kmh=50"});
  EXPECT_EQ(c.run.seed, 42u);
  EXPECT_DOUBLE_EQ(c.ego.speed_kmh, 50.0);
}

TEST(CosimConfig, EffectiveIniReadsBackToTheSameValues) {
  std::string effective;
  const CosimConfig a = loadCosimConfig(kDefaultIni, {"driver.lead_Te_s=0.123456789"}, &effective);
  const std::string ini = writeIni("canyon_effective.ini", effective);
  std::string again;
  const CosimConfig b = loadCosimConfig(ini, {}, &again);
  EXPECT_EQ(effective, again);
  EXPECT_DOUBLE_EQ(b.driver.lead_Te_s, 0.123456789);
  EXPECT_EQ(a.scenario.net_file, b.scenario.net_file);
}

TEST(CosimConfig, CrossFieldChecks) {
  // duration must be a whole number of steps.
  EXPECT_NE(errorOf(kDefaultIni, {"run.duration_s=1.005", "run.dt_s=0.01"}).find("whole number"),
            std::string::npos);
  EXPECT_NE(errorOf(kDefaultIni, {"sumo.connect=localhost:1234"}).find("libtraci"),
            std::string::npos);
}

// driver.profile gives the driver's defaults; a key set in the file or with --set wins.
TEST(CosimConfig, DriverProfileGivesTheDefaultsAndExplicitKeysWin) {
  const CosimConfig paper = loadCosimConfig(kDefaultIni, {});
  EXPECT_EQ(paper.driver_profile, "paper");
  EXPECT_EQ(paper.driver.control_noise_sd, driverProfile("paper").control_noise_sd);
  EXPECT_EQ(paper.driver_preroll_s, driverProfile("paper").preroll_s);
  const CosimConfig smooth = loadCosimConfig(kDefaultIni, {"driver.profile=smooth"});
  EXPECT_EQ(smooth.driver.control_noise_sd, 0.04);
  EXPECT_EQ(smooth.driver.control_noise_corr_time_s, 0.5);
  EXPECT_EQ(smooth.driver.neuromuscular_lag_s, 0.1);
  EXPECT_EQ(smooth.driver_preroll_s, 0.0);
  // Order does not matter: the key wins over the profile either way.
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{"driver.profile=smooth", "driver.control_noise_sd=0.2"},
        std::vector<std::string>{"driver.control_noise_sd=0.2", "driver.profile=smooth"}}) {
    const CosimConfig c = loadCosimConfig(kDefaultIni, sets);
    EXPECT_EQ(c.driver.control_noise_sd, 0.2);
    EXPECT_EQ(c.driver.neuromuscular_lag_s, 0.1);
  }
  // The effective configuration reads back to the same driver.
  std::string effective;
  loadCosimConfig(kDefaultIni, {"driver.profile=smooth"}, &effective);
  const CosimConfig again =
      loadCosimConfig(writeIni("canyon_profile_effective.ini", effective), {});
  EXPECT_EQ(again.driver.control_noise_sd, 0.04);
  EXPECT_EQ(again.driver_profile, "smooth");
  const std::string err = errorOf(kDefaultIni, {"driver.profile=wild"});
  EXPECT_NE(err.find("driver.profile"), std::string::npos) << err;
  EXPECT_NE(err.find("paper"), std::string::npos) << err;
  EXPECT_NE(err.find("smooth"), std::string::npos) << err;
}

}  // namespace
}  // namespace canyon::cosim

namespace canyon::cosim {
namespace {

TEST(ConfigSchema, StringListsAndOptionalNumbers) {
  std::vector<std::string> route = {"x"};
  std::optional<double> start;
  ConfigSchema s;
  s.addStringList("scenario.route", &route, "route edges");
  s.addOptionalDouble("ego.start_s_m", &start, "start", ConfigRange{0, 100});
  s.load("", {"scenario.route= a , b,c", "ego.start_s_m=12.5"});
  EXPECT_EQ(route, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(start, 12.5);
  EXPECT_EQ(s.values().at("scenario.route"), "a,b,c");
  s.load("", {"scenario.route=", "ego.start_s_m="});
  EXPECT_TRUE(route.empty());
  EXPECT_FALSE(start.has_value());
  EXPECT_EQ(s.values().at("ego.start_s_m"), "");  // written back empty: reads back as none
  auto error = [&](const std::string& set) {
    try {
      s.load("", {set});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("scenario.route=a,,b").find("'scenario.route' = 'a,,b': an empty name"),
            std::string::npos);
  EXPECT_NE(error("ego.start_s_m=101").find("'ego.start_s_m' = '101': out of range"),
            std::string::npos);
  EXPECT_NE(error("ego.start_s_m=abc").find("not a number"), std::string::npos);
}

TEST(CosimConfig, TheBsSectorIsConfigurationAndChecked) {
  const CosimConfig c = loadCosimConfig(kDefaultIni, {"bs.sector_az_max_deg=60"});
  EXPECT_DOUBLE_EQ(c.bs_sector.beamOptions().bs_az_max_rad, 60.0 * 3.14159265358979323846 / 180);
  EXPECT_EQ(c.bs_sector.beamOptions().bs_el_min_rad,
            radio::InitialAccessBeamOptions{}.bs_el_min_rad);  // defaults bit-identical
  EXPECT_EQ(loadCosimConfig(kDefaultIni, {}).bs_sector.beamOptions().bs_az_max_rad,
            radio::InitialAccessBeamOptions{}.bs_az_max_rad);
  EXPECT_NE(errorOf(kDefaultIni, {"bs.sector_el_max_deg=-40"}).find("bs.sector_el_min_deg = -30"),
            std::string::npos);
  EXPECT_NE(errorOf(kDefaultIni, {"bs.sector_az_max_deg=100"}).find("bs.sector_az_max_deg"),
            std::string::npos);
}

}  // namespace
}  // namespace canyon::cosim
