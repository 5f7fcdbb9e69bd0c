#pragma once

#include <filesystem>
#include <string>

#include "cosim/commands/RunCommand.h"
#include "cosim/config/CosimConfig.h"

// `cosim import`: replays an external ray-traced trajectory through the radio model (and the
// tracker) as if it had been traced here, writing the same records and summary.json as `run`.
namespace canyon::cosim {

struct ImportRequest {
  std::string format = "authors-raytrace";  ///< the only format so far
  std::string dir;                          ///< the export's directory
  double export_tx_power_dbm = 0.0;         ///< transmit power the export's powers refer to
};

/// Replays the export through `config`'s radio and tracker; the export's BS position replaces
/// config.bs's (and config.ini says so). Throws ConfigError (bad request, or `out.dir` may not be
/// written), std::runtime_error (file and line of a bad export, I/O) or Interrupted.
void runImport(const CosimConfig& config, const ImportRequest& request, const RunOutput& out);

}  // namespace canyon::cosim
