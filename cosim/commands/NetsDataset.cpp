#include "cosim/commands/NetsDataset.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "cosim/loop/RecordReplay.h"
#include "cosim/records/TrajectoryFile.h"
#include "tracker/common/Statistics.h"

namespace canyon::cosim {
namespace fs = std::filesystem;
using tracker::nets::ChatInputsOptions;

std::vector<TrajectoryRecord> readDataset(const std::string& file) {
  if (file.empty()) throw std::invalid_argument("--data FILE.h5 is required");
  if (!fs::is_regular_file(file)) throw std::runtime_error("cannot open dataset '" + file + "'");
  std::vector<TrajectoryRecord> records = readTrajectoryFile(file);
  if (records.empty()) throw std::runtime_error("dataset '" + file + "' holds no trajectory");
  return records;
}

// The trajectories of one split ("all": every one).
std::vector<TrajectoryRecord> splitOf(std::vector<TrajectoryRecord> records,
                                      const std::string& split, const std::string& file) {
  if (split == "all") return records;
  std::vector<TrajectoryRecord> out;
  for (TrajectoryRecord& r : records)
    if (r.split == split) out.push_back(std::move(r));
  if (out.empty())
    throw std::runtime_error("dataset '" + file + "' has no trajectory with split = " + split +
                             " (a dataset of `cosim dataset` marks each trajectory train or test)");
  return out;
}

void checkRecords(const std::vector<TrajectoryRecord>& records, const std::string& file) {
  for (const TrajectoryRecord& r : records) {
    if (r.num_paths < 1)
      throw std::runtime_error("dataset '" + file + "', trajectory " + std::to_string(r.index) +
                               ": no channel estimates (the tracker did not run; num_paths = " +
                               std::to_string(r.num_paths) + ")");
    if (r.num_paths != records.front().num_paths)
      throw std::runtime_error("dataset '" + file + "': trajectories with N_est " +
                               std::to_string(records.front().num_paths) + " and " +
                               std::to_string(r.num_paths));
  }
}

std::vector<TrajectoryRecord> trainSplitOf(const std::vector<std::string>& files) {
  if (files.empty()) throw std::invalid_argument("--data FILE.h5 is required");
  std::vector<TrajectoryRecord> out;
  int offset = 0;
  for (const std::string& file : files) {
    std::vector<TrajectoryRecord> train = splitOf(readDataset(file), "train", file);
    checkRecords(train, file);
    if (!out.empty() && train.front().num_paths != out.front().num_paths)
      throw std::runtime_error("dataset '" + file + "' has N_est " +
                               std::to_string(train.front().num_paths) + ", '" + files.front() +
                               "' has " + std::to_string(out.front().num_paths));
    int last = offset;
    for (TrajectoryRecord& r : train) {
      r.index += offset;
      last = std::max(last, r.index + 1);
      out.push_back(std::move(r));
    }
    offset = last;
  }
  return out;
}

tracker::LocalizationGeometry geometryOf(const ChatInputsOptions& o) {
  tracker::LocalizationGeometry g;
  g.ego = o.ego;
  g.bs = o.bs;
  return g;
}

ChatInputsOptions inputsFor(const TrajectoryRecord& r) {
  ChatInputsOptions o;
  o.num_paths = r.num_paths;
  const tracker::LocalizationGeometry g = geometryOfRecord(r);
  o.ego = g.ego;
  o.bs = g.bs;
  return o;
}

std::string percentileText(std::vector<double> v, const char* unit) {
  if (v.empty()) return "no output";
  std::sort(v.begin(), v.end());
  char buf[120];
  std::snprintf(buf, sizeof buf, "p50 %.3f, p80 %.3f, p95 %.3f %s (%zu steps)",
                tracker::percentileOfSorted(v, 50), tracker::percentileOfSorted(v, 80),
                tracker::percentileOfSorted(v, 95), unit, v.size());
  return buf;
}

// Closed-loop errors of replays (own histories) on the trajectories they came from.
}  // namespace canyon::cosim
