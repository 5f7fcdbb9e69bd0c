#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "cosim/config/CosimConfig.h"

// `cosim dataset`: N ego trajectories of a scenario (the paper's 32: 24 train, 8 test), each one
// `cosim run` with its own seed and a random start on the ego lane, run in worker processes and
// gathered into one HDF5 file (docs/dataset.md).
namespace canyon::cosim {

struct DatasetRequest {
  std::string config_file;             ///< scenario .ini (--config), required
  std::vector<std::string> overrides;  ///< --set key=value, applied to every trajectory
  std::filesystem::path out_file;      ///< the dataset (.h5), written atomically
  bool overwrite = false;              ///< an existing out_file may be replaced
  int num_trajectories = 32;           ///< N, [1, 9999]
  /// K: the last K trajectories are the test split, [0, N]; -1 = N / 4 (8 of the paper's 32).
  int num_test_trajectories = -1;
  int jobs = 0;  ///< parallel worker processes, >= 0 (0 = the number of cores)
  /// Range of ego.start_x_m, m; NaN = the longest range that keeps the whole run on the lane
  /// (egoStartRange).
  double start_x_min_m = std::numeric_limits<double>::quiet_NaN();
  double start_x_max_m = std::numeric_limits<double>::quiet_NaN();
  /// Ego lanes and desired speeds [km/h] to draw from, comma-separated ("0,1,2,3"); each
  /// trajectory takes one of each, uniformly from its seed. Empty: the configuration's.
  std::string lanes;
  std::string speeds_kmh;
  std::filesystem::path executable;  ///< the `cosim` the workers run; empty = this process
  bool quiet = false;                ///< no progress bar and no per-trajectory lines

  bool IsValid(std::string* why) const;
};

/// One planned trajectory: a `cosim run` with these overrides.
struct DatasetTrajectory {
  int index = 0;
  std::uint64_t seed = 0;  ///< its run.seed, streamSeed(base run.seed, kDatasetStream, index)
  double start_x_m = 0.0;  ///< its ego.start_x_m, uniform in the start range (1 mm steps)
  std::string lane;        ///< its ego.lane when DatasetRequest::lanes is given, else empty
  std::string speed_kmh;   ///< its ego.speed_kmh when DatasetRequest::speeds_kmh is given
  std::string split;       ///< "train" or "test"
  std::vector<std::string> overrides;  ///< the request's --set, then run.seed and ego.start_x_m
};

struct DatasetPlan {
  /// The start range; with several lanes or speeds the union of theirs (each trajectory draws
  /// from the range of its own lane and speed).
  double start_x_min_m = 0.0, start_x_max_m = 0.0;
  int num_test_trajectories = 0;
  std::string effective_ini;  ///< the base configuration (--config with the request's --set)
  std::vector<DatasetTrajectory> trajectories;
};

/// Where the ego may start (x of its centre, m) so that a whole run of run.duration_s at
/// ego.speed_kmh (or the lane's limit, if higher) stays on its lane, 5 m clear of both ends:
/// read from the lane's shape in scenario.net_file. Throws ConfigError when the run is longer
/// than the lane allows.
/// The range is in the start's configuration key: ego.start_x_m (x) on a straight single-edge
/// road along +x, as before routes, else ego.start_s_m (arc length along the route).
struct StartRange {
  double min_x_m = 0.0;  ///< lowest value of `key`
  double max_x_m = 0.0;  ///< highest value of `key`
  std::string key = "ego.start_x_m";
};
StartRange egoStartRange(const CosimConfig& config);
/// The part of egoStartRange() whose whole run (every 0.1 m of it, along the route) stays
/// inside the BS sector (|az| <= bs.sector_az_max_deg from the BS boresight): where the BS's beams
/// and the tracker's AoD dictionary reach the ego, as in the paper's trajectories (the authors' ds1
/// runs x = 122..153 m in front of the BS at x = 120 m). Throws ConfigError when empty.
StartRange egoCoveredStartRange(const CosimConfig& config);

/// Validates `request` and plans its trajectories (deterministic: the same request gives the
/// same seeds and starts). Throws ConfigError naming the option or key and its allowed range.
DatasetPlan planDataset(const DatasetRequest& request);

/// Runs the plan's trajectories through runJobs() into `<out_file>.partial.d/NNNN/`, gathers
/// their records.h5 into `out_file` (atomically) and removes the temporary directory. A failed
/// trajectory is reported with its reason and the command throws std::runtime_error without
/// writing `out_file`; the finished trajectories stay in the temporary directory and a rerun
/// of the same command reuses them.
void runDataset(const DatasetRequest& request);

}  // namespace canyon::cosim
