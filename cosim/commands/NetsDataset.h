#pragma once

#include <string>
#include <vector>

#include "cosim/records/TrajectoryRecord.h"
#include "tracker/localization/LocalizationTypes.h"
#include "tracker/nets/ChatInputs.h"

// The dataset side of `cosim train` and `cosim evaluate-nets`: a file of `cosim dataset` read,
// split and checked, and the nets' input options it implies.
namespace canyon::cosim {

/// Every trajectory of `file`; throws std::invalid_argument (no file given) or
/// std::runtime_error naming the file (missing, unreadable, empty).
std::vector<TrajectoryRecord> readDataset(const std::string& file);
/// The trajectories of one split ("train", "test"; "all": every one); throws naming `file`
/// when the split is empty.
std::vector<TrajectoryRecord> splitOf(std::vector<TrajectoryRecord> records,
                                      const std::string& split, const std::string& file);
/// Every record has channel estimates, all with the same N_est; throws naming `file`.
void checkRecords(const std::vector<TrajectoryRecord>& records, const std::string& file);
/// The train trajectories of every file, pooled, checked as checkRecords() (N_est equal across
/// the files too). Trajectory numbers (the validation split's groups) of the second and later
/// files are offset past the earlier files' so that they stay distinct. Throws
/// std::invalid_argument without a file, std::runtime_error naming the file otherwise.
std::vector<TrajectoryRecord> trainSplitOf(const std::vector<std::string>& files);
/// The nets' inputs for a dataset's record: its N_est, array layout and BS.
tracker::nets::ChatInputsOptions inputsFor(const TrajectoryRecord& record);
/// The geometry the inputs were made with.
tracker::LocalizationGeometry geometryOf(const tracker::nets::ChatInputsOptions& options);
/// "p50 / p80 / p95 = a / b / c UNIT (n steps)" of `values`.
std::string percentileText(std::vector<double> values, const char* unit);

}  // namespace canyon::cosim
