#include "cosim/commands/ImportCommand.h"

#include <chrono>
#include <cstdio>
#include <vector>

#include "channel/sources/AuthorsRaytraceSource.h"
#include "cosim/commands/RunCommand.h"
#include "cosim/config/ConfigSchema.h"
#include "cosim/config/PlausibleRegion.h"
#include "cosim/jobs/Interrupt.h"
#include "cosim/jobs/ProgressLine.h"
#include "cosim/loop/TrackingRun.h"
#include "cosim/records/Provenance.h"
#include "cosim/records/Recorder.h"
#include "cosim/records/RunDirectory.h"
#include "cosim/records/SummaryFile.h"

namespace canyon::cosim {

void runImport(const CosimConfig& requested, const ImportRequest& request, const RunOutput& out) {
  if (request.format != "authors-raytrace")
    throw ConfigError("--format '" + request.format + "': allowed formats: authors-raytrace");
  if (request.dir.empty()) throw ConfigError("--dir: the export's directory is required");
  channel::AuthorsRaytraceOptions import_options;
  import_options.export_tx_power_dbm = request.export_tx_power_dbm;
  // Read (and validate) everything before anything is written.
  auto source = std::make_unique<channel::AuthorsRaytraceSource>(request.dir, import_options);
  const channel::AuthorsRaytraceSource& recorded = *source;

  // The export's BS position wins over the configuration's (its array faces the road as ours);
  // config.ini and records.h5 say so, so that a replay of the records sees the same geometry.
  CosimConfig config = requested;
  config.bs.position_world_m = recorded.bsPosition();
  const std::string effective_ini = makeConfigSchema(&config).effectiveIni();
  // The receiver's plausible region is the configuration's map (the default scene's); an export
  // of another map would have every fix rejected. Checked here, by the harness, on the export's
  // poses (truth the receiver never reads).
  const tracker::PlausibleRegion region = plausibleRegionOf(config);
  for (int k = 0; k < recorded.numSnapshots(); ++k) {
    const Eigen::Vector2d p = recorded.egoPose(k).center_world_m;
    if (!region.contains(p))
      throw ConfigError(
          request.dir + ": the ego at snapshot " + std::to_string(k) + " (" +
          std::to_string(p.x()) + ", " + std::to_string(p.y()) +
          ") m is outside tracker.plausible_region_m = " + config.tracker.plausible_region_m +
          " (the map of the configuration): give the export's scene with --config, "
          "or --set tracker.plausible_region_m=XMIN,YMIN,XMAX,YMAX");
  }

  RunDirectory dir(out.dir, out.overwrite);
  writeFileAtomically(dir.file("config.ini"), effective_ini + "\n# cosim import --format " +
                                                  request.format + " --dir " + request.dir + "\n");
  TrackingRun tracking(config, std::move(source), config.bs, nullptr, dir.file(""));
  Recorder recorder(dir.file(""));
  const auto t0 = std::chrono::steady_clock::now();
  const int n = recorded.numSnapshots();
  StepProgress progress("cosim import", n, out.quiet);
  for (int k = 0; k < n; ++k) {
    throwIfInterrupted();
    channel::TrafficSnapshot snap;
    snap.step = k;
    snap.time_s = k * config.run.dt_s;
    snap.ego = recorded.egoPose(k);
    EgoStepState ego;
    ego.step = k;
    ego.time_s = snap.time_s;
    ego.pose.position_m = snap.ego.center_world_m;
    ego.pose.heading_rad = snap.ego.heading_rad;
    if (k > 0) {
      const channel::EgoPose prev = recorded.egoPose(k - 1);
      ego.speed_mps = (snap.ego.center_world_m - prev.center_world_m).norm() / config.run.dt_s;
    }
    snap.ego.speed_mps = ego.speed_mps;
    recorder.write(ego, {});
    tracking.step(snap);
    progress.step(k + 1);
  }
  progress.finish();
  const double total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  recorder.close();

  nlohmann::ordered_json summary;
  summary["provenance"] = provenanceJson();
  summary["steps"] = n;
  summary["source"] = request.format + ":" + request.dir;
  tracking.finish(&summary);
  summary["timing_ms_per_step"]["total"] = total_ms / std::max(1, n);
  writeFileAtomically(dir.file("summary.json"), summaryFileText(summary));
  throwIfInterrupted();
  dir.commit();
  std::printf("cosim import: %d snapshots from %s -> %s\n", n, request.dir.c_str(),
              dir.target().c_str());
  printSummaryTable(summary);
}

}  // namespace canyon::cosim
