#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "cosim/config/CosimConfig.h"
#include "cosim/loop/TrackingRun.h"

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
/// estimates): another simulator's hook into the loop (adapters/ns3).
RunResult runScenario(const CosimConfig& config, const std::string& effective_ini,
                      const RunOutput& out,
                      const std::function<void(const TrajectoryStep&)>& on_step = {});

/// runScenario() one step at a time (the Python module steps it): construction writes
/// config.ini and starts SUMO; step() runs one closed-loop step; finish() writes summary.json
/// and commits the directory. A receiver's failure (ReceiverFailure) ends the run like a SUMO
/// failure (summary "end" = receiver_failed, the records up to the step kept) and is rethrown.
/// Destroyed unfinished, it leaves nothing behind.
class ScenarioRun {
 public:
  ScenarioRun(const CosimConfig& config, const std::string& effective_ini, const RunOutput& out,
              RunReceivers receivers = {});
  ~ScenarioRun();
  ScenarioRun(const ScenarioRun&) = delete;
  ScenarioRun& operator=(const ScenarioRun&) = delete;

  /// One step; requires running().
  void step();
  /// False once the last step is done (or a receiver failed).
  bool running() const;
  /// Writes the summary and commits the run directory; once, after the last step.
  RunResult finish();
  /// summary.json's content (after finish()).
  const nlohmann::ordered_json& summary() const;
  const TrackingRun& tracking() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace canyon::cosim
