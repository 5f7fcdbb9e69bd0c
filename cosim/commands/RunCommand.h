#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cosim/config/CosimConfig.h"
#include "cosim/records/TrajectoryRecord.h"

namespace canyon::cosim {

/// Result of one closed-loop run.
struct RunResult {
  int steps = 0;
  std::string end;          ///< RunEnd as text
  std::string end_message;  ///< why the run stopped early, empty when completed
  bool ok = true;           ///< false when SUMO removed, teleported or collided the ego
};

/// The short table `cosim run` and `cosim import` print: errors per estimator and timing.
void printSummaryTable(const nlohmann::ordered_json& summary);

/// How runScenario() writes and reports.
struct RunOutput {
  std::filesystem::path dir;  ///< the run directory (RunDirectory: written atomically)
  bool overwrite = false;     ///< an earlier cosim result at `dir` may be replaced
  bool quiet = false;         ///< no summary table, no progress
};

/// One run of a scenario into `out.dir`: config.ini, ego.csv, traffic.csv, summary.json and the
/// tracking records. Progress goes to stdout on runs longer than a few seconds. Throws
/// ConfigError when `out.dir` may not be written, std::runtime_error on SUMO or I/O failures
/// and Interrupted on SIGINT / SIGTERM (nothing left behind in any case).
/// `on_step` (optional) is called after every step with the step's record (truth and
/// estimates), before SUMO advances: another simulator's hook into the loop (adapters/ns3).
RunResult runScenario(const CosimConfig& config, const std::string& effective_ini,
                      const RunOutput& out,
                      const std::function<void(const TrajectoryStep&)>& on_step = {});

}  // namespace canyon::cosim
