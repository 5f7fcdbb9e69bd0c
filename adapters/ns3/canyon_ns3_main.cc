// canyon-ns3: cosim's channel and the tracker's beams in ns-3's spectrum model (docs/ns3.md).
//   canyon-ns3 replay   --run RUN_DIR --out DIR [options]       ns-3 owns the clock
//   canyon-ns3 lockstep --config FILE [--set k=v ...] --out DIR [options]
//                                                              cosim is the master
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <ns3/simulator.h>

#include "adapters/ns3/CosimSide.h"
#include "adapters/ns3/LinkOutput.h"
#include "adapters/ns3/LinkScene.h"

namespace fs = std::filesystem;
using namespace canyon::ns3adapter;

namespace {

constexpr int kExitUsage = 2, kExitRunStopped = 3, kExitCheckFailed = 4;

const char* kUsage =
    "usage:\n"
    "  canyon-ns3 replay   --run RUN_DIR --out DIR [options]\n"
    "  canyon-ns3 lockstep --config FILE [--set key=value ...] --out DIR [options]\n"
    "options:\n"
    "  --resource-blocks N  resource blocks of 1.44 MHz around f_c, odd (default 133)\n"
    "  --velocities         the car's velocity in ns-3 (Doppler within a step; default: zero\n"
    "                       velocities, block fading over each step)\n"
    "  --check-db X         exit 4 when ns-3's gain at f_c and cosim's differ by more than X dB\n"
    "  --plot               draw DIR/ns3.png (matplotlib)\n"
    "replay reads RUN_DIR/records.h5 (cosim run / import); lockstep runs cosim's loop (SUMO,\n"
    "ray tracer, radio, tracker) into DIR/run and advances ns-3 by run.dt_s after every step.\n"
    "DIR must be new or empty; it gets ns3_link.csv and ns3_snr_rb.csv.\n";

struct Args {
  std::string command, run, config, out;
  std::vector<std::string> sets;
  LinkSceneOptions scene;
  double check_db = -1.0;
  bool plot = false;
};

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw BadInput("a command is required");
  a.command = argv[1];
  if (a.command != "replay" && a.command != "lockstep")
    throw BadInput("unknown command '" + a.command + "' (allowed: replay, lockstep)");
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw BadInput(k + " needs a value");
      return argv[++i];
    };
    auto number = [&](const std::string& v) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !std::isfinite(x))
        throw BadInput(k + " " + v + ": not a number");
      return x;
    };
    if (k == "--run")
      a.run = value();
    else if (k == "--config")
      a.config = value();
    else if (k == "--out")
      a.out = value();
    else if (k == "--set")
      a.sets.push_back(value());
    else if (k == "--velocities")
      a.scene.velocities = true;
    else if (k == "--plot")
      a.plot = true;
    else if (k == "--check-db") {
      a.check_db = number(value());
      if (!(a.check_db >= 0.0)) throw BadInput("--check-db: allowed >= 0");
    } else if (k == "--resource-blocks") {
      const double n = number(value());
      if (n != std::floor(n) || n < 1 || n > 100000 || static_cast<int>(n) % 2 == 0)
        throw BadInput("--resource-blocks " + std::to_string(n) + ": allowed odd, 1..99999");
      a.scene.num_resource_blocks = static_cast<int>(n);
    } else {
      throw BadInput("unknown option '" + k + "'");
    }
  }
  if (a.out.empty()) throw BadInput("--out DIR is required");
  if (a.command == "replay" && a.run.empty()) throw BadInput("--run RUN_DIR is required");
  if (a.command == "lockstep" && a.config.empty()) throw BadInput("--config FILE is required");
  if (a.command == "replay" && (!a.config.empty() || !a.sets.empty()))
    throw BadInput("--config / --set belong to lockstep; replay uses the run's configuration");
  if (fs::exists(a.out) && !(fs::is_directory(a.out) && fs::is_empty(a.out)))
    throw BadInput("--out " + a.out +
                   ": exists and is not an empty directory (nothing is "
                   "replaced)");
  return a;
}

/// The probes of a step: a tenth of a step after its start.
std::vector<ns3::Time> probeOffsets(double dt_s) {
  return {ns3::Seconds(0.1 * dt_s)};
}

int run(const Args& a) {
  const fs::path target = fs::absolute(a.out);
  const fs::path stage = target.parent_path() / ("." + target.filename().string() + ".partial-" +
                                                 std::to_string(::getpid()));
  fs::create_directories(stage);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } cleanup{stage};

  std::unique_ptr<LinkOutput> output;
  std::unique_ptr<LinkScene> scene;
  double dt_s = 0.01;
  int first_step = 0;
  auto start = [&](const LinkGeometry& g) {
    output = std::make_unique<LinkOutput>(g, a.scene);
    scene =
        std::make_unique<LinkScene>(g, a.scene, [&](const ProbeResult& p) { output->addProbe(p); });
    dt_s = g.dt_s;
  };
  bool completed = true;
  int steps = 0;
  if (a.command == "replay") {
    const RunSteps rs = readRunRecords(a.run);
    start(rs.geometry);
    if (!rs.steps.empty()) first_step = rs.steps.front().step;
    for (const LinkStep& s : rs.steps) {
      output->addStep(s);
      scene->ScheduleStep(s, ns3::Seconds((s.step - first_step) * dt_s), probeOffsets(dt_s));
    }
    steps = static_cast<int>(rs.steps.size());
    ns3::Simulator::Run();
  } else {
    LockstepRequest req{a.config, a.sets, (stage / "run").string()};
    completed = runLockstep(req, start, [&](const LinkStep& s) {
      if (steps == 0) first_step = s.step;
      ++steps;
      output->addStep(s);
      // ns-3 stands at the step's start: load it, probe it, advance by run.dt_s.
      scene->ScheduleStep(s, ns3::Simulator::Now(), probeOffsets(dt_s));
      ns3::Simulator::Stop(ns3::Seconds(dt_s));
      ns3::Simulator::Run();
    });
  }
  output->write(stage.string());
  const auto [tracker_bps, genie_bps] = output->meanShannonBoundBps();
  const int dropped = scene->droppedPaths();
  scene.reset();
  ns3::Simulator::Destroy();

  if (fs::exists(target)) fs::remove(target);  // empty (checked)
  fs::rename(stage, target);
  cleanup.dir.clear();
  std::printf("canyon-ns3 %s: %d steps, %d probes -> %s\n", a.command.c_str(), steps,
              output->probes(), target.c_str());
  std::printf(
      "  ns-3 vs cosim beamformed gain at f_c: max |difference| %.5f dB over %d probes"
      " (%d without a reference)\n",
      output->maxAbsDifferenceDb(), output->probes(), output->unmatched());
  std::printf(
      "  Shannon bound (not a throughput), best array per step, mean: tracker's beams "
      "%.2f Gbit/s, genie's %.2f Gbit/s\n",
      tracker_bps * 1e-9, genie_bps * 1e-9);
  if (dropped > 0)
    std::printf("  %d paths beyond ns-3's 255 clusters per link were dropped (the weakest)\n",
                dropped);
  std::fflush(stdout);
  if (a.plot) {
    const std::string cmd = std::string("\"") + CANYON_PYTHON +
                            "\" \"" CANYON_SOURCE_DIR "/adapters/ns3/plot_ns3.py\" \"" +
                            target.string() + "\"";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "canyon-ns3: the plot failed (%s)\n", cmd.c_str());
      return 1;
    }
  }
  if (!completed) {
    std::fprintf(stderr, "canyon-ns3: cosim's run stopped early (records kept in %s/run)\n",
                 target.c_str());
    return kExitRunStopped;
  }
  if (a.check_db >= 0.0 && (output->maxAbsDifferenceDb() > a.check_db || output->unmatched())) {
    std::fprintf(stderr, "canyon-ns3: cross-check failed: %.5f dB > %.5f dB or %d unmatched\n",
                 output->maxAbsDifferenceDb(), a.check_db, output->unmatched());
    return kExitCheckFailed;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::cout << kUsage;
    return 0;
  }
  try {
    return run(parse(argc, argv));
  } catch (const Interrupted& e) {
    std::cerr << "canyon-ns3: " << e.what() << "; nothing was written\n";
    return 128 + e.signalNumber();
  } catch (const BadInput& e) {
    std::cerr << "canyon-ns3: " << e.what() << "\n\n" << kUsage;
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "canyon-ns3: error: " << e.what() << "\n";
    return 1;
  }
}
