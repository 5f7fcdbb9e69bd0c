#pragma once

#include <string>

#include <vector>
#include "cosim/records/OutputCommit.h"
#include "cosim/sumo/NetFile.h"

#include "channel/Path.h"
#include "channel/TrafficSnapshot.h"
#include "channel/radio/ArrayLayout.h"
#include "channel/raytrace/Scene.h"

// Top-view PNG of one traced step: writes the side files scripts/plot_trace.py reads
// (buildings as a SUMO polygon file, vehicles CSV, paths CSV, a JSON of the BS, the ego and its
// arrays and the lanes) into a fresh temporary directory, runs the script (Subprocess) and
// moves the PNG into place (written under a temporary name, then renamed). Part of the
// application, not of the channel library: a library does not start Python.
namespace canyon::cosim {

struct TracePlotInput {
  const channel::Scene* scene = nullptr;  ///< buildings; required
  const channel::TrafficSnapshot* snapshot =
      nullptr;                              ///< ego pose and the other vehicles; required
  const channel::PathSet* paths = nullptr;  ///< required
  radio::BsArray bs;
  radio::EgoArrayLayout layout;
  double tx_power_dbm = 45.0;  ///< for the paths' power in dBm (the colour scale)
  /// The road: every lane's centreline and width, from the scenario's net (readNetLaneShapes);
  /// empty: no road is drawn.
  std::vector<NetLaneShape> lanes;
  double ego_length_m = 5.0;
  double ego_width_m = 2.0;
  std::string title;
};

struct TracePlotOptions {
  std::string script_path;                  ///< scripts/plot_trace.py; required
  std::string python = "/usr/bin/python3";  ///< the command gives pythonInterpreter()
  bool keep_temp_dir = false;               ///< keep the side files (debugging)
  /// What was at the PNG's path when the command started: replaced only when `overwrite`; any
  /// other file there at the end is left alone (OutputConflict, commitOutput).
  OutputSnapshot before;
  bool overwrite = false;
};

/// Writes `png_path`. Returns false and says why when python3 or matplotlib is missing, the
/// script fails (its output is quoted) or a file cannot be written.
bool writeTracePlot(const TracePlotInput& input, const std::string& png_path,
                    const TracePlotOptions& options, std::string* error);

}  // namespace canyon::cosim
