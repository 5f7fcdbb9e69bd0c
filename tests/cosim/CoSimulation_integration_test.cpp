// SUMO in the loop: both backends, the plug-in (multi-client) mode, and failure paths.
#include "cosim/sumo/CoSimulation.h"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cosim/config/CosimConfig.h"

extern char** environ;

namespace canyon::cosim {
namespace {

const std::string kDefaultIni = CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini";

std::vector<EgoStepState> runEgo(const CosimConfig& config, int* max_others = nullptr) {
  CoSimulation sim(config, makeTrafficBackend(config.sumo.backend));
  sim.start();
  std::vector<EgoStepState> out;
  do {
    out.push_back(sim.current());
    if (max_others) *max_others = std::max(*max_others, static_cast<int>(sim.others().size()));
  } while (sim.advance());
  EXPECT_EQ(sim.end(), RunEnd::kCompleted) << sim.endMessage();
  return out;
}

TEST(CoSimulation, TenSecondsWithTrafficIdenticalInBothBackends) {
  CosimConfig config = loadCosimConfig(kDefaultIni, {"run.duration_s=10", "ego.start_x_m=40"});
  int others = 0;
  const std::vector<EgoStepState> a = runEgo(config, &others);
  config.sumo.backend = "libtraci";
  const std::vector<EgoStepState> b = runEgo(config);
  ASSERT_EQ(a.size(), 1000u);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GT(others, 25) << "the default scenario should have traffic";
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].pose.position_m.x(), b[i].pose.position_m.x()) << "step " << i;
    ASSERT_EQ(a[i].pose.position_m.y(), b[i].pose.position_m.y()) << "step " << i;
    ASSERT_EQ(a[i].pose.heading_rad, b[i].pose.heading_rad) << "step " << i;
    ASSERT_EQ(a[i].speed_mps, b[i].speed_mps) << "step " << i;
  }
  // The ego moved along its lane and stayed on it.
  EXPECT_GT(a.back().pose.position_m.x() - a.front().pose.position_m.x(), 100.0);
  for (const EgoStepState& s : a) {
    ASSERT_LT(std::abs(s.lateral_offset_m), 1.0) << "step " << s.step;
    ASSERT_EQ(s.lane_index, 3) << "step " << s.step;
  }
}

TEST(CoSimulation, SameSeedSameRunDifferentSeedDifferentDriver) {
  CosimConfig config = loadCosimConfig(kDefaultIni, {"run.duration_s=1"});
  const std::vector<EgoStepState> a = runEgo(config);
  const std::vector<EgoStepState> b = runEgo(config);
  config.run.seed = 7;
  const std::vector<EgoStepState> c = runEgo(config);
  ASSERT_EQ(a.size(), b.size());
  bool differs = false;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].pose.heading_rad, b[i].pose.heading_rad);
    differs |= a[i].pose.heading_rad != c[i].pose.heading_rad;
  }
  EXPECT_TRUE(differs);
}

// The paper profile's pre-roll: the ego arrives at ego.start_x_m (to a few centimetres) already
// wandering, as a car that has been driving; without it the ego starts on the centreline.
TEST(CoSimulation, PrerollStartsTheEgoInItsWanderNearTheStart) {
  CosimConfig config = loadCosimConfig(kDefaultIni, {"run.duration_s=0.05"});
  ASSERT_GT(config.driver_preroll_s, 0.0);
  double heading_dev_deg = 0.0;
  const int seeds = 6;
  for (int seed = 1; seed <= seeds; ++seed) {
    config.run.seed = static_cast<std::uint64_t>(seed);
    const EgoStepState first = runEgo(config).front();
    EXPECT_NEAR(first.pose.position_m.x(), *config.ego.start_x_m, 0.05) << "seed " << seed;
    EXPECT_LT(std::abs(first.lateral_offset_m), 1.0) << "seed " << seed;
    heading_dev_deg += std::abs(first.heading_deviation_rad) * 180.0 / M_PI / seeds;
  }
  // The stationary |heading deviation| of the paper profile is ~0.7 deg typical.
  EXPECT_GT(heading_dev_deg, 0.2);
  config.driver_preroll_s = 0.0;
  const EgoStepState cold = runEgo(config).front();
  EXPECT_NEAR(cold.lateral_offset_m, 0.0, 1e-9);
  EXPECT_NEAR(cold.heading_deviation_rad, 0.0, 1e-12);
}

TEST(CoSimulation, MalformedNetworkFailsNamingTheFile) {
  const std::filesystem::path bad = std::filesystem::temp_directory_path() / "canyon_bad.net.xml";
  std::ofstream(bad) << "<net><edge id=\"main\"><lane id=\"main_0\" shape=\"oops\"";
  try {
    // The configuration check reads the network already (the ego's lane and start).
    CosimConfig config = loadCosimConfig(kDefaultIni, {"scenario.net_file=" + bad.string()});
    CoSimulation sim(config, makeTrafficBackend("libsumo"));
    sim.start();
    FAIL() << "a malformed network must not load";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
}

int freePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  ::close(fd);
  return port;
}

pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0) << args[0];
  return pid;
}

int waitFor(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CoSimulation, PluginModeJoinsAnotherClientsSimulation) {
  // A SUMO shared by two TraCI clients: a trivial other client (order 1) that owns the traffic,
  // and cosim (order 2), which only adds and steers the ego.
  const int port = freePort();
  const CosimConfig base = loadCosimConfig(kDefaultIni, {});
  const pid_t sumo = spawn({"sumo", "-n", base.scenario.net_file, "--step-length", "0.01",
                            "--remote-port", std::to_string(port), "--num-clients", "2",
                            "--xml-validation", "never", "--no-step-log", "true"});
  const std::string client = CANYON_SOURCE_DIR "/tests/cosim/data/other_traci_client.py";
  const pid_t other = spawn({"/usr/bin/python3", client, std::to_string(port), "400"});

  CosimConfig config = loadCosimConfig(
      kDefaultIni, {"sumo.backend=libtraci", "sumo.connect=localhost:" + std::to_string(port),
                    "sumo.client_order=2", "run.duration_s=2", "run.warmup_s=0.5"});
  int others = 0;
  const std::vector<EgoStepState> ego = runEgo(config, &others);
  EXPECT_EQ(ego.size(), 200u);
  EXPECT_GT(others, 0) << "the other client's vehicles are visible";
  EXPECT_GT(ego.back().pose.position_m.x(), ego.front().pose.position_m.x() + 20.0);
  EXPECT_EQ(waitFor(other), 0) << "the other client ran to its end";
  EXPECT_EQ(waitFor(sumo), 0);
}

TEST(CoSimulation, EgoRemovedByAnotherClientStopsTheRunWithAMessage) {
  const int port = freePort();
  const CosimConfig base = loadCosimConfig(kDefaultIni, {});
  const pid_t sumo = spawn({"sumo", "-n", base.scenario.net_file, "--step-length", "0.01",
                            "--remote-port", std::to_string(port), "--num-clients", "2",
                            "--xml-validation", "never", "--no-step-log", "true"});
  const std::string client = CANYON_SOURCE_DIR "/tests/cosim/data/other_traci_client.py";
  const pid_t other = spawn({"/usr/bin/python3", client, std::to_string(port), "300", "150"});
  const CosimConfig config = loadCosimConfig(
      kDefaultIni, {"sumo.backend=libtraci", "sumo.connect=localhost:" + std::to_string(port),
                    "sumo.client_order=2", "run.duration_s=2", "run.warmup_s=0.5"});
  auto sim = std::make_unique<CoSimulation>(config, makeTrafficBackend(config.sumo.backend));
  sim->start();
  int steps = 1;
  while (sim->advance()) ++steps;
  EXPECT_EQ(sim->end(), RunEnd::kEgoRemoved);
  EXPECT_NE(sim->endMessage().find("removed the ego"), std::string::npos) << sim->endMessage();
  EXPECT_GT(steps, 50);
  EXPECT_LT(steps, 200);
  sim.reset();  // closes the connection, so SUMO can finish with the other client
  EXPECT_EQ(waitFor(other), 0);
  EXPECT_EQ(waitFor(sumo), 0);
}

TEST(CoSimulation, EndOfTheLaneEndsTheRun) {
  const CosimConfig config =
      loadCosimConfig(kDefaultIni, {"ego.start_x_m=215", "run.duration_s=5"});
  CoSimulation sim(config, makeTrafficBackend("libsumo"));
  sim.start();
  while (sim.advance()) {
  }
  EXPECT_EQ(sim.end(), RunEnd::kEgoArrived) << sim.endMessage();
  EXPECT_LT(sim.current().step, 200);
  EXPECT_GT(sim.current().pose.position_m.x(), 220.0);
}

TEST(CosimCommand, UnknownKeyFailsWithMessageAndNoOutput) {
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("canyon_cmd_out_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " run --config " + kDefaultIni +
                          " --set run.no_such_key=1 --out " + out.string() + " 2>" + out.string() +
                          ".err";
  const int rc = std::system(cmd.c_str());
  EXPECT_NE(rc, 0);
  std::ifstream err(out.string() + ".err");
  std::stringstream ss;
  ss << err.rdbuf();
  EXPECT_NE(ss.str().find("run.no_such_key"), std::string::npos) << ss.str();
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CosimCommand, RunWritesRecordsAndConfig) {
  // Per process: another clone's suite may run at the same time and share /tmp.
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("canyon_cmd_run_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const std::string cmd = std::string(COSIM_EXECUTABLE) + " run --config " + kDefaultIni +
                          " --set run.duration_s=0.5 --out " + out.string() + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (const char* f : {"config.ini", "ego.csv", "traffic.csv", "paths.csv", "radio.csv",
                        "tracking.csv", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  std::ifstream ego(out / "ego.csv");
  int lines = 0;
  for (std::string line; std::getline(ego, line);) ++lines;
  EXPECT_EQ(lines, 51);  // header + 50 steps
  // The saved configuration reruns to the same records.
  const std::filesystem::path again = out.string() + "_again";
  std::filesystem::remove_all(again);
  const std::string cmd2 = std::string(COSIM_EXECUTABLE) + " run --config " +
                           (out / "config.ini").string() + " --out " + again.string() +
                           " >/dev/null";
  ASSERT_EQ(std::system(cmd2.c_str()), 0);
  // Same config and seed: byte-identical records (noise, beams and estimates included).
  for (const char* f :
       {"ego.csv", "traffic.csv", "paths.csv", "radio.csv", "tracking.csv", "records.h5"}) {
    std::ifstream a(out / f, std::ios::binary), b(again / f, std::ios::binary);
    std::stringstream sa, sb;
    sa << a.rdbuf();
    sb << b.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << f;
  }
}

}  // namespace
}  // namespace canyon::cosim
