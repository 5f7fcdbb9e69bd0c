#include "cosim/commands/RunCommand.h"
#include "cosim/commands/SceneWarnings.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "channel/radio/Constants.h"
#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/SceneLoader.h"
#include "cosim/jobs/Interrupt.h"
#include "cosim/jobs/ProgressLine.h"
#include "cosim/loop/TrackingRun.h"
#include "cosim/records/OrderedJsonFile.h"
#include "cosim/records/Provenance.h"
#include "cosim/records/Recorder.h"
#include "cosim/records/RunDirectory.h"
#include "cosim/records/SummaryFile.h"
#include "cosim/sumo/CoSimulation.h"
#include "tracker/common/Statistics.h"

namespace canyon::cosim {

namespace {

channel::TrafficSnapshot snapshotOf(const CoSimulation& sim) {
  channel::TrafficSnapshot snap;
  snap.step = sim.current().step;
  snap.time_s = sim.current().time_s;
  snap.ego.center_world_m = sim.current().pose.position_m;
  snap.ego.heading_rad = sim.current().pose.heading_rad;
  snap.ego.speed_mps = sim.current().speed_mps;
  snap.others.reserve(sim.others().size());
  for (const TrafficVehicle& v : sim.others()) {
    channel::VehicleBox b;
    b.id = v.id;
    b.type = v.type;
    b.center_world_m = v.center_m;
    b.heading_rad = v.heading_rad;
    b.length_m = v.length_m;
    b.width_m = v.width_m;
    b.height_m = v.height_m;
    snap.others.push_back(std::move(b));
  }
  return snap;
}

}  // namespace

void printSummaryTable(const nlohmann::ordered_json& summary) {
  // The number at `keys` below `j`; NaN (printed "nan") when absent or null.
  auto at = [](const nlohmann::ordered_json* j, std::initializer_list<const char*> keys) {
    for (const char* k : keys) j = j ? member(*j, k) : nullptr;
    return j && j->is_number() ? j->get<double>() : NAN;
  };
  const nlohmann::ordered_json* pos = member(summary, "position_error_m");
  const nlohmann::ordered_json* av = member(summary, "availability");
  if (pos) {
    std::printf("  %-22s %8s %8s %8s %8s %8s\n", "position error [m]", "p50", "p80", "p95", "mean",
                "avail");
    for (const char* e : {"wls", "ekf", "ukf", "vpchat", "fused"}) {
      if (!member(*pos, e)) continue;
      std::printf("  %-22s %8.3f %8.3f %8.3f %8.3f %7.0f%%\n", e, at(pos, {e, "p50"}),
                  at(pos, {e, "p80"}), at(pos, {e, "p95"}), at(pos, {e, "mean"}),
                  100.0 * at(av, {e}));
    }
  }
  const nlohmann::ordered_json* ori = member(summary, "orientation_error_deg");
  if (ori && member(*ori, "vochat"))
    std::printf("  %-22s %8.3f %8.3f %8.3f %8.3f %7.0f%%\n", "vochat heading [deg]",
                at(ori, {"vochat", "p50"}), at(ori, {"vochat", "p80"}), at(ori, {"vochat", "p95"}),
                at(ori, {"vochat", "mean"}), 100.0 * at(av, {"vochat"}));
  for (const auto& [key, label] :
       {std::pair{"road_direction", "  road direction [deg]"},
        std::pair{"ekf", "  ekf heading [deg]"}, std::pair{"fused", "  fused heading [deg]"}})
    if (ori && member(*ori, key))
      std::printf("  %-22s %8.3f %8.3f %8.3f %8.3f\n", label, at(ori, {key, "p50"}),
                  at(ori, {key, "p80"}), at(ori, {key, "p95"}), at(ori, {key, "mean"}));
  if (const nlohmann::ordered_json* crlb = member(summary, "crlb")) {
    for (const auto& [key, label] : {std::pair{"position_m", "CRLB position [m]"},
                                     std::pair{"heading_deg", "CRLB heading [deg]"}})
      if (member(*crlb, key))
        std::printf("  %-22s %8.2e %8.2e %8.2e %8.2e\n", label, at(crlb, {key, "p50"}),
                    at(crlb, {key, "p80"}), at(crlb, {key, "p95"}), at(crlb, {key, "mean"}));
  }
  if (av && member(*av, "fmomp"))
    std::printf(
        "  F-MOMP steps with a path: front %.0f%%, back %.0f%%, right %.0f%%, left %.0f%%; "
        "track losses per 100 steps %.1f\n",
        100.0 * at(av, {"fmomp", "front"}), 100.0 * at(av, {"fmomp", "back"}),
        100.0 * at(av, {"fmomp", "right"}), 100.0 * at(av, {"fmomp", "left"}),
        at(member(summary, "track"), {"losses_per_100_steps"}));
  const nlohmann::ordered_json* ch = member(summary, "channel_error");
  if (ch && member(*ch, "delay_ns")) {
    std::printf("  %-22s %8s %8s %8s\n", "channel error", "p50", "p80", "p95");
    for (const char* e : {"delay_ns", "aoa_az_deg", "aoa_el_deg", "aod_az_deg", "aod_el_deg"})
      std::printf("  %-22s %8.3f %8.3f %8.3f\n", e, at(ch, {e, "p50"}), at(ch, {e, "p80"}),
                  at(ch, {e, "p95"}));
  }
  const nlohmann::ordered_json* t = member(summary, "timing_ms_per_step");
  if (t) {
    std::printf("  timing [ms/step]:");
    for (const char* e : {"sumo", "driver", "raytrace", "radio", "fmomp", "localization", "nets",
                          "python_receiver", "receiver", "crlb", "total"})
      if (member(*t, e)) std::printf(" %s %.3f", e, at(t, {e}));
    std::printf("\n");
    if (member(*t, "total_per_step"))
      std::printf("  step wall time [ms]: p50 %.3f, p80 %.3f, p95 %.3f\n",
                  at(t, {"total_per_step", "p50"}), at(t, {"total_per_step", "p80"}),
                  at(t, {"total_per_step", "p95"}));
  }
}

struct ScenarioRun::Impl {
  Impl(const CosimConfig& c, const std::string& effective_ini, const RunOutput& out,
       RunReceivers receivers)
      : config(c),
        quiet(out.quiet),
        dir(out.dir, out.overwrite),
        config_written((writeFileAtomically(dir.file("config.ini"), effective_ini), true)),
        sim(config, makeTrafficBackend(config.sumo.backend)),
        progress("cosim run",
                 static_cast<int>(std::lround(config.run.duration_s / config.run.dt_s)), quiet) {
    sim.start();
    recorder.emplace(dir.file(""));
    channel::BuildingsReport scene_report;
    auto tracer = std::make_unique<channel::ImageMethodTracer>(
        channel::loadScene(config.scenario.buildings_file, config.scenario.building_tags,
                           &scene_report),
        config.bs, config.ego_arrays, config.raytrace);
    // What the loader assumed (OpenStreetMap footprints without a height, say) is the user's
    // to know; the records are written all the same.
    if (!quiet)
      printSceneWarnings(std::cerr, "cosim run", config.scenario.buildings_file, scene_report);
    const channel::Scene* scene = &tracer->scene();
    tracking.emplace(config, std::move(tracer), config.bs, scene, dir.file(""),
                     std::move(receivers));
    t0 = std::chrono::steady_clock::now();
    step_start = t0;
  }

  CosimConfig config;
  bool quiet;
  RunDirectory dir;
  bool config_written;
  CoSimulation sim;
  std::optional<Recorder> recorder;
  std::optional<TrackingRun> tracking;
  StepProgress progress;
  std::vector<double> lateral_abs_m, heading_dev_abs_deg, step_ms;
  double sumo_ms = 0.0, driver_ms = 0.0;
  std::chrono::steady_clock::time_point t0, step_start;
  int steps = 0;
  bool more = true;
  std::string receiver_failure;  ///< the ReceiverFailure message, when one ended the run
  nlohmann::ordered_json summary;
  bool finished = false;
  RunResult result;
};

ScenarioRun::ScenarioRun(const CosimConfig& config, const std::string& effective_ini,
                         const RunOutput& out, RunReceivers receivers)
    : impl_(std::make_unique<Impl>(config, effective_ini, out, std::move(receivers))) {}

ScenarioRun::~ScenarioRun() = default;

bool ScenarioRun::running() const {
  return impl_->more;
}

const TrackingRun& ScenarioRun::tracking() const {
  return *impl_->tracking;
}

const nlohmann::ordered_json& ScenarioRun::summary() const {
  return impl_->summary;
}

void ScenarioRun::step() {
  Impl& r = *impl_;
  CoSimulation& sim = r.sim;
  throwIfInterrupted();
  r.recorder->write(sim.current(), sim.others());
  try {
    r.tracking->step(snapshotOf(sim));
  } catch (const ReceiverFailure& e) {
    // As a SUMO failure: the run ends here and keeps its records up to this step.
    r.receiver_failure = e.what();
    r.more = false;
    ++r.steps;
    finish();
    throw;
  }
  r.lateral_abs_m.push_back(std::abs(sim.current().lateral_offset_m));
  r.heading_dev_abs_deg.push_back(std::abs(radToDeg(sim.current().heading_deviation_rad)));
  r.sumo_ms += sim.lastSumoMs();
  r.driver_ms += sim.lastDriverMs();
  ++r.steps;
  r.more = sim.advance();
  const auto now = std::chrono::steady_clock::now();
  r.step_ms.push_back(std::chrono::duration<double, std::milli>(now - r.step_start).count());
  r.step_start = now;
  r.progress.step(r.steps);
}

RunResult ScenarioRun::finish() {
  Impl& r = *impl_;
  if (r.finished) return r.result;
  CoSimulation& sim = r.sim;
  const int steps = r.steps;
  r.progress.finish();
  const double total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - r.t0).count();
  r.recorder->close();

  RunResult result;
  result.steps = steps;
  const bool failed = !r.receiver_failure.empty();
  result.end = failed ? "receiver_failed" : toString(sim.end());
  result.end_message = failed ? r.receiver_failure : sim.endMessage();
  result.ok = !failed && (sim.end() == RunEnd::kCompleted || sim.end() == RunEnd::kEgoArrived);

  nlohmann::ordered_json& summary = r.summary;
  summary["provenance"] = provenanceJson();
  summary["steps"] = steps;
  summary["end"] = result.end;
  if (!result.end_message.empty()) summary["end_message"] = result.end_message;
  summary["ego_insertion_cleared_vehicles"] = sim.egoInsertionClearedVehicles();
  summary["ego_lateral_offset_abs_m"] = percentileSummary(r.lateral_abs_m);
  summary["ego_heading_deviation_abs_deg"] = percentileSummary(r.heading_dev_abs_deg);
  r.tracking->finish(&summary, result.end);
  nlohmann::ordered_json& timing = summary["timing_ms_per_step"];
  timing["sumo"] = r.sumo_ms / steps;
  timing["driver"] = r.driver_ms / steps;
  timing["total"] = total_ms / steps;
  timing["total_per_step"] = percentileSummary(r.step_ms);
  // The real-time budget: the share of steps whose wall time exceeded the step length.
  const double dt_ms = r.config.run.dt_s * 1e3;
  timing["over_budget_fraction"] =
      static_cast<double>(std::count_if(r.step_ms.begin(), r.step_ms.end(),
                                        [&](double ms) { return ms > dt_ms; })) /
      std::max(1, steps);
  writeFileAtomically(r.dir.file("summary.json"), summaryFileText(summary));
  throwIfInterrupted();
  r.dir.commit();
  r.finished = true;
  r.result = result;
  if (!r.quiet) {
    std::printf("cosim run: %d steps (%s) -> %s\n", steps, result.end.c_str(),
                r.dir.target().c_str());
    if (sim.egoInsertionClearedVehicles() > 0)
      std::printf(
          "  %d background vehicle(s) removed from the ego's start so that SUMO could "
          "insert it\n",
          sim.egoInsertionClearedVehicles());
    std::vector<double> lateral = r.lateral_abs_m, heading = r.heading_dev_abs_deg;
    std::sort(lateral.begin(), lateral.end());
    std::sort(heading.begin(), heading.end());
    std::printf(
        "  ego |lateral offset| p50 %.3f m, p95 %.3f m; |heading deviation| p50 %.3f deg, "
        "p95 %.3f deg\n",
        tracker::percentileOfSorted(lateral, 50), tracker::percentileOfSorted(lateral, 95),
        tracker::percentileOfSorted(heading, 50), tracker::percentileOfSorted(heading, 95));
    printSummaryTable(summary);
    if (!result.end_message.empty())
      std::printf("  stopped early: %s\n", result.end_message.c_str());
  }
  return result;
}

RunResult runScenario(const CosimConfig& config, const std::string& effective_ini,
                      const RunOutput& out,
                      const std::function<void(const TrajectoryStep&)>& on_step) {
  ScenarioRun run(config, effective_ini, out);
  while (run.running()) {
    run.step();
    if (on_step) on_step(run.tracking().record().steps.back());
  }
  return run.finish();
}

}  // namespace canyon::cosim
