// At recorded steps of a real closed-loop run (SUMO, ray tracer, radio, tracker): ns-3's received
// power at f_c with the tracker's beams equals cosim's own beamformed gain, for all four arrays,
// downlink and uplink, in lockstep and in replay of the run's records.h5 (docs/ns3.md).
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <ns3/simulator.h>

#include "adapters/ns3/CosimSide.h"
#include "adapters/ns3/LinkScene.h"

namespace fs = std::filesystem;

namespace canyon::ns3adapter {
namespace {

double db(double x) {
  return 10.0 * std::log10(x);
}

struct Collected {
  std::map<int, LinkStep> steps;
  std::vector<ProbeResult> probes;
};

/// Every probe against cosim's gain of its step; returns the worst |difference| in dB.
double checkAgainstCosim(const Collected& c) {
  double worst = 0.0;
  std::set<std::tuple<int, Direction>> seen;  // (array, direction) with the tracker's beams
  for (const ProbeResult& p : c.probes) {
    const CarArrayStep& a = c.steps.at(p.step).arrays[p.array];
    const double ref = p.beams == BeamChoice::kTracker ? a.cosim_gain_tracker : a.cosim_gain_genie;
    EXPECT_GT(ref, 0.0);
    EXPECT_GT(p.gain_at_carrier, 0.0);
    const double diff = std::abs(db(p.gain_at_carrier) - db(ref));
    EXPECT_LT(diff, 0.01) << "step " << p.step << " array " << p.array;
    worst = std::max(worst, diff);
    if (p.beams == BeamChoice::kTracker) seen.insert({p.array, p.direction});
  }
  EXPECT_EQ(seen.size(), 8u) << "every array, downlink and uplink, with the tracker's beams";
  return worst;
}

TEST(CrossCheck, LockstepAndReplayEqualCosimsBeamformedGain) {
  const fs::path dir =
      fs::temp_directory_path() / ("canyon_ns3_crosscheck_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const double dt_s = 0.01;
  const int wanted_steps = 20;

  // (b) Lockstep: cosim is the master and advances ns-3 by run.dt_s after every step.
  Collected lock;
  std::unique_ptr<LinkScene> scene;
  LockstepRequest req{CANYON_SOURCE_DIR "/scenarios/urban_canyon/default.ini",
                      {"run.duration_s=" + std::to_string(wanted_steps * dt_s)},
                      (dir / "run").string()};
  int steps = 0;
  const bool ok = runLockstep(
      req,
      [&](const LinkGeometry& g) {
        ASSERT_DOUBLE_EQ(g.dt_s, dt_s);
        scene = std::make_unique<LinkScene>(
            g, LinkSceneOptions{}, [&](const ProbeResult& p) { lock.probes.push_back(p); });
      },
      [&](const LinkStep& s) {
        EXPECT_NEAR(ns3::Simulator::Now().GetSeconds(), steps * dt_s, 1e-12);
        ++steps;
        lock.steps[s.step] = s;
        scene->ScheduleStep(s, ns3::Simulator::Now(), {ns3::Seconds(0.001)});
        ns3::Simulator::Stop(ns3::Seconds(dt_s));
        ns3::Simulator::Run();
      });
  scene.reset();
  ns3::Simulator::Destroy();
  ASSERT_TRUE(ok);
  ASSERT_GE(steps, wanted_steps);
  const double worst_lock = checkAgainstCosim(lock);
  std::printf("lockstep: %d steps, %zu probes, worst |ns-3 - cosim| %.6f dB\n", steps,
              lock.probes.size(), worst_lock);

  // (a) Replay: ns-3 owns the clock and reads the run's records.h5.
  const RunSteps rs = readRunRecords((dir / "run").string());
  ASSERT_EQ(static_cast<int>(rs.steps.size()), steps);
  Collected replay;
  {
    LinkScene s(rs.geometry, LinkSceneOptions{},
                [&](const ProbeResult& p) { replay.probes.push_back(p); });
    const int first = rs.steps.front().step;
    for (const LinkStep& st : rs.steps) {
      replay.steps[st.step] = st;
      s.ScheduleStep(st, ns3::Seconds((st.step - first) * dt_s), {ns3::Seconds(0.001)});
    }
    ns3::Simulator::Run();
  }
  ns3::Simulator::Destroy();
  checkAgainstCosim(replay);
  // The records hold what the loop had: the same gains to the last bit.
  ASSERT_EQ(replay.probes.size(), lock.probes.size());
  for (std::size_t i = 0; i < lock.probes.size(); ++i)
    EXPECT_EQ(replay.probes[i].gain_per_rb, lock.probes[i].gain_per_rb) << i;

  // The command line on the same run: replay with the check, then a refused --out.
  const std::string exe = CANYON_NS3_EXECUTABLE;
  const fs::path out = dir / "replay";
  const std::string cmd = exe + " replay --run " + (dir / "run").string() + " --out " +
                          out.string() + " --check-db 0.01 > " + (dir / "log").string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_TRUE(fs::exists(out / "ns3_link.csv"));
  EXPECT_TRUE(fs::exists(out / "ns3_snr_rb.csv"));
  const auto before = fs::last_write_time(out / "ns3_link.csv");
  const int again = std::system((cmd + " 2>/dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(again), 2);  // --out exists and is not empty: nothing replaced
  EXPECT_EQ(fs::last_write_time(out / "ns3_link.csv"), before);
  fs::remove_all(dir);
}

TEST(CrossCheck, RejectsARunDirectoryWithoutRecords) {
  const fs::path dir =
      fs::temp_directory_path() / ("canyon_ns3_norecords_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EXPECT_THROW(readRunRecords(dir.string()), BadInput);
  const std::string cmd = std::string(CANYON_NS3_EXECUTABLE) + " replay --run " + dir.string() +
                          " --out " + (dir / "out").string() + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace canyon::ns3adapter
