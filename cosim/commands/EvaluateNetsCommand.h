#pragma once

#include <iosfwd>
#include <string>

// `cosim evaluate-nets`: the trained VO-ChAT / VP-ChAT on a dataset's test trajectories, replayed
// through the loop's receiver pipeline (cosim/loop/RecordReplay), against WLS with the true / no
// orientation, the EKF and the dataset run's UKF. docs/networks.md "Training from datasets".
namespace canyon::cosim {

struct EvaluateRequest {
  std::string data_file;
  std::string vo_model;            ///< required
  std::string vp_model;            ///< optional: without it VP-ChAT is not evaluated
  std::string out_dir;             ///< written: steps.csv, summary.json (created)
  double prior_heading_deg = 0.0;  ///< as TrainRequest
  std::string split = "test";      ///< trajectories evaluated ("test", "train" or "all")
  int threads = 1;                 ///< torch threads for inference, >= 1
  bool overwrite = false;          ///< an earlier result in out_dir may be replaced
};

/// Replays the test trajectories: per step VO-ChAT (own history) -> WLS -> VP-ChAT (own
/// history), exactly as ChatTracker runs in the loop, plus WLS with the true / no orientation,
/// the EKF on the VO-ChAT fixes and the dataset run's UKF. Writes DIR/steps.csv and
/// DIR/summary.json and prints a table.
void runEvaluateNets(const EvaluateRequest& request, std::ostream& progress);

/// The command-line entry for main.cpp (parse, --help, run); returns the exit code.
int evaluateNetsMain(int argc, char** argv);

}  // namespace canyon::cosim
