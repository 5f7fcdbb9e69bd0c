#pragma once

#include <string>
#include <vector>

#include "cosim/calibration/DriverFit.h"
#include "cosim/calibration/MotionStatistics.h"
#include "cosim/config/CosimConfig.h"

// `cosim calibrate-driver`: fits the driver model's free parameters to recorded trajectories
// (the authors' export format, or our run directories' ego.csv), then checks the fit in the full
// co-simulation (SUMO, the scenario of --config) over several seeds, beside the configuration's
// own driver. docs/driver_model.md "Calibration" describes the statistics and the fit.
namespace canyon::cosim {

struct CalibrateDriverRequest {
  std::vector<std::string> dirs;  ///< trajectories: authors' export folders or run directories
  std::string out_dir;            ///< written (a RunDirectory)
  bool overwrite = false;
  int fit_seeds = 64;         ///< simulated trajectories per evaluation of the fit, >= 1
  int validation_seeds = 10;  ///< full co-simulation runs per driver, >= 0
  bool plot = true;           ///< motion.png through scripts/plot_driver_calibration.py
};

struct RecordedMotion {
  MotionTrace trace;
  double speed_mps = 0.0;  ///< mean speed, from the positions
};

/// The heading and lateral series of a trajectory folder: the authors' export (AP_pos.txt,
/// UE_pos.txt, orisPerShot.mat; lateral = y, their street runs along +x) or a cosim run directory (ego.csv; lateral = lateral_offset_m). Throws
/// std::runtime_error naming the folder when it is neither or cannot be read.
RecordedMotion readRecordedMotion(const std::string& dir);

void runCalibrateDriver(const CosimConfig& config, const CalibrateDriverRequest& request);

int calibrateDriverMain(int argc, char** argv);

}  // namespace canyon::cosim
