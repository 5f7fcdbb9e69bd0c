#include "cosim/commands/CalibrateDriverCommand.h"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include "channel/sources/AuthorsRaytraceSource.h"
#include "cosim/commands/RunCommand.h"
#include "cosim/config/ConfigSchema.h"
#include "cosim/config/ResourcePaths.h"
#include "cosim/jobs/Interrupt.h"
#include "cosim/jobs/PythonScript.h"
#include "cosim/records/CsvFields.h"
#include "cosim/records/OutputFile.h"
#include "cosim/records/RunDirectory.h"
#include "cosim/records/SummaryFile.h"
#include "tracker/common/Statistics.h"

namespace canyon::cosim {
namespace fs = std::filesystem;
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

RecordedMotion readEgoCsv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = splitCsvFields(line);
  const auto column = [&](const char* name) {
    const int c = csvColumn(header, name);
    if (c < 0)
      throw std::runtime_error(file.string() + ": no column '" + name + "' (not a cosim ego.csv)");
    return static_cast<std::size_t>(c);
  };
  const std::size_t t_col = column("time_s"), h_col = column("heading_deg"),
                    y_col = column("lateral_offset_m"), v_col = column("speed_mps");
  RecordedMotion m;
  m.trace.name = file.parent_path().string();
  std::vector<double> times, speeds;
  for (int row = 2; std::getline(in, line); ++row) {
    const std::vector<std::string> c = splitCsvFields(line);
    try {
      times.push_back(std::stod(c.at(t_col)));
      m.trace.heading_rad.push_back(std::stod(c.at(h_col)) / kDeg);
      m.trace.lateral_m.push_back(std::stod(c.at(y_col)));
      speeds.push_back(std::stod(c.at(v_col)));
    } catch (const std::exception&) {
      throw std::runtime_error(file.string() + ":" + std::to_string(row) + ": not a number row");
    }
  }
  if (times.size() < 3) throw std::runtime_error(file.string() + ": fewer than 3 steps");
  m.trace.dt_s = (times.back() - times.front()) / static_cast<double>(times.size() - 1);
  double v = 0.0;
  for (double s : speeds) v += s;
  m.speed_mps = v / static_cast<double>(speeds.size());
  return m;
}

RecordedMotion readAuthorsExport(const std::string& dir) {
  const channel::AuthorsRaytraceSource source(dir, channel::AuthorsRaytraceOptions{});
  const int n = source.numSnapshots();
  if (n < 3) throw std::runtime_error(dir + ": fewer than 3 snapshots");
  RecordedMotion m;
  m.trace.name = dir;
  m.trace.dt_s = 0.01;  // the export's snapshot period (data/authors_raytrace/README.md)
  // The authors' street runs along +x (data/authors_raytrace/README.md): y is across it.
  const Eigen::Vector2d first = source.egoPose(0).center_world_m;
  const Eigen::Vector2d chord = source.egoPose(n - 1).center_world_m - first;
  for (int k = 0; k < n; ++k) {
    const channel::EgoPose p = source.egoPose(k);
    m.trace.heading_rad.push_back(p.heading_rad);
    m.trace.lateral_m.push_back(p.center_world_m.y());
  }
  m.speed_mps = chord.norm() / ((n - 1) * m.trace.dt_s);
  return m;
}

// statistic name, unit, value getter: the rows of the side-by-side table.
struct Row {
  const char* name;
  double (*get)(const MotionStatistics&);
};
const Row kRows[] = {
    {"heading change per step p50 [deg]",
     [](const MotionStatistics& s) { return s.heading_change_p50_deg; }},
    {"heading deviation from its mean p50 [deg]",
     [](const MotionStatistics& s) { return s.heading_deviation_p50_deg; }},
    {"heading deviation from its mean p95 [deg]",
     [](const MotionStatistics& s) { return s.heading_deviation_p95_deg; }},
    {"heading standard deviation [deg]",
     [](const MotionStatistics& s) { return s.heading_sd_deg; }},
    {"heading change lag-1 autocorrelation",
     [](const MotionStatistics& s) { return s.heading_change_acf1; }},
    {"heading power 0.5-2 Hz [deg^2]", [](const MotionStatistics& s) { return s.band_low_deg2; }},
    {"heading power 2-10 Hz [deg^2]", [](const MotionStatistics& s) { return s.band_mid_deg2; }},
    {"heading power 10-50 Hz [deg^2]", [](const MotionStatistics& s) { return s.band_high_deg2; }},
    {"lateral deviation from its mean p95 [m]",
     [](const MotionStatistics& s) { return s.lateral_deviation_p95_m; }},
};

nlohmann::ordered_json statisticsJson(const MotionStatistics& s) {
  nlohmann::ordered_json j;
  j["trajectories"] = s.trajectories;
  j["steps"] = s.steps;
  for (const Row& r : kRows) j[r.name] = r.get(s);
  return j;
}

// Full co-simulation runs (SUMO, the scenario's traffic, tracker off: the motion does not
// depend on it) of `driver` with `preroll_s` for seeds 1..n; the ego.csv of each, as traces.
std::vector<MotionTrace> cosimulate(CosimConfig config,
                                    const driver::LookaheadDriverOptions& driver, double preroll_s,
                                    int n, const std::string& label) {
  config.driver = driver;
  config.driver_preroll_s = preroll_s;
  config.tracker.enabled = false;
  const fs::path tmp =
      fs::temp_directory_path() / ("canyon_calibrate_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(tmp);
  std::vector<MotionTrace> traces;
  try {
    for (int seed = 1; seed <= n; ++seed) {
      config.run.seed = static_cast<std::uint64_t>(seed);
      const fs::path dir = tmp / ("seed_" + std::to_string(seed));
      CosimConfig copy = config;
      const RunResult r =
          runScenario(config, makeConfigSchema(&copy).effectiveIni(), {dir, false, true});
      if (!r.ok)
        throw std::runtime_error("validation run (" + label + ", seed " + std::to_string(seed) +
                                 ") stopped: " + r.end_message);
      MotionTrace t = readEgoCsv(dir / "ego.csv").trace;
      t.name = label + " seed " + std::to_string(seed);
      traces.push_back(std::move(t));
      std::printf("cosim calibrate-driver: %s run, seed %d of %d done\n", label.c_str(), seed, n);
      std::fflush(stdout);
    }
  } catch (...) {
    fs::remove_all(tmp);
    throw;
  }
  fs::remove_all(tmp);
  return traces;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void writeSeries(const fs::path& file,
                 const std::vector<std::pair<std::string, const std::vector<MotionTrace>*>>& sets) {
  OutputFile f(file);
  f.write("set,trajectory,step,time_s,heading_deviation_deg,lateral_deviation_m\n");
  for (const auto& [label, traces] : sets) {
    const std::size_t shown = std::min<std::size_t>(traces->size(), 3);
    for (std::size_t i = 0; i < shown; ++i) {
      const MotionTrace& t = (*traces)[i];
      double h = 0.0, y = 0.0;
      for (std::size_t k = 0; k < t.heading_rad.size(); ++k) {
        h += t.heading_rad[k];
        y += t.lateral_m[k];
      }
      h /= static_cast<double>(t.heading_rad.size());
      y /= static_cast<double>(t.lateral_m.size());
      for (std::size_t k = 0; k < t.heading_rad.size(); ++k)
        f.print("%s,%zu,%zu,%.3f,%.5f,%.5f\n", label.c_str(), i, k, static_cast<double>(k) * t.dt_s,
                (t.heading_rad[k] - h) * kDeg, t.lateral_m[k] - y);
    }
  }
  f.close();
}

}  // namespace

RecordedMotion readRecordedMotion(const std::string& dir) {
  if (fs::exists(fs::path(dir) / "ego.csv")) return readEgoCsv(fs::path(dir) / "ego.csv");
  if (fs::exists(fs::path(dir) / "UE_pos.txt")) return readAuthorsExport(dir);
  throw std::runtime_error(dir +
                           ": neither a cosim run directory (ego.csv) nor an export in the "
                           "authors' format (UE_pos.txt, orisPerShot.mat)");
}

void runCalibrateDriver(const CosimConfig& config, const CalibrateDriverRequest& r) {
  if (r.dirs.empty()) throw ConfigError("--dir: at least one trajectory folder is required");
  if (r.out_dir.empty()) throw ConfigError("--out DIR is required");
  if (r.fit_seeds < 1)
    throw ConfigError("--fit-seeds " + std::to_string(r.fit_seeds) + ": allowed >= 1");
  if (r.validation_seeds < 0)
    throw ConfigError("--validation-seeds " + std::to_string(r.validation_seeds) +
                      ": allowed >= 0");
  // Read everything before anything is written.
  std::vector<MotionTrace> recorded;
  std::vector<double> speeds, lengths;
  for (const std::string& d : r.dirs) {
    RecordedMotion m = readRecordedMotion(d);
    speeds.push_back(m.speed_mps);
    lengths.push_back(static_cast<double>(m.trace.heading_rad.size()));
    recorded.push_back(std::move(m.trace));
  }
  const MotionStatistics target = motionStatistics(recorded);
  RunDirectory out(r.out_dir, r.overwrite);

  DriverSimulationOptions sim;
  sim.speed_mps = tracker::percentile(speeds, 50);
  sim.steps = static_cast<int>(std::lround(tracker::percentile(lengths, 50)));
  sim.dt_s = recorded.front().dt_s;
  sim.seeds = r.fit_seeds;
  std::printf("cosim calibrate-driver: %d trajectories (%d steps), %.2f m/s; fitting\n",
              target.trajectories, target.steps, sim.speed_mps);
  std::fflush(stdout);
  const DriverFitResult fit = fitDriver(target, config.driver, sim);
  throwIfInterrupted();
  const MotionStatistics start_sim = motionStatistics(simulateDriver(config.driver, sim));

  std::vector<MotionTrace> run_fitted, run_config;
  if (r.validation_seeds > 0) {
    // The fit compared stationary wander (DriverSimulationOptions::burn_in_s): so does the
    // fitted driver's validation, through the pre-roll.
    run_fitted = cosimulate(config, fit.fitted, std::max(config.driver_preroll_s, sim.burn_in_s),
                            r.validation_seeds, "fitted");
    run_config = cosimulate(config, config.driver, config.driver_preroll_s, r.validation_seeds,
                            "configured");
  }

  // fit.json: what was fitted, to what, how well.
  nlohmann::ordered_json j;
  nlohmann::ordered_json& in = j["recorded"];
  for (std::size_t i = 0; i < r.dirs.size(); ++i) in["trajectory_" + std::to_string(i)] = r.dirs[i];
  j["speed_mps"] = sim.speed_mps;
  j["steps_per_trajectory"] = sim.steps;
  for (const FittedParameter& p : fit.parameters) {
    nlohmann::ordered_json& e = j["fitted"][p.key];
    e["value"] = p.value;
    e["lower"] = p.lower;
    e["upper"] = p.upper;
  }
  j["mismatch"] = fit.mismatch;
  j["evaluations"] = fit.evaluations;
  j["statistics"]["recorded"] = statisticsJson(target);
  j["statistics"]["driver_model_fitted"] = statisticsJson(fit.simulated);
  j["statistics"]["driver_model_configured"] = statisticsJson(start_sim);
  if (!run_fitted.empty()) {
    j["statistics"]["cosim_fitted"] = statisticsJson(motionStatistics(run_fitted));
    j["statistics"]["cosim_configured"] = statisticsJson(motionStatistics(run_config));
  }
  writeFileAtomically(out.file("fit.json"), summaryFileText(j));

  // fitted.ini: the [driver] values, to paste into a scenario.
  std::string ini = "# cosim calibrate-driver: the fitted driver (fit.json)\n[driver]\n";
  for (const FittedParameter& p : fit.parameters)
    ini += p.key.substr(p.key.find('.') + 1) + " = " + number(p.value) + "\n";
  writeFileAtomically(out.file("fitted.ini"), ini);

  // table.md: side by side.
  std::string md = "| statistic | recorded (" + std::to_string(target.trajectories) +
                   ") | model, fitted | model, configured";
  if (!run_fitted.empty())
    md += " | cosim, fitted (" + std::to_string(r.validation_seeds) +
          " seeds) | cosim, configured (" + std::to_string(r.validation_seeds) + " seeds)";
  md += " |\n| --- | --- | --- | --- |" + std::string(run_fitted.empty() ? "" : " --- | --- |") +
        "\n";
  const MotionStatistics cf =
      run_fitted.empty() ? MotionStatistics{} : motionStatistics(run_fitted);
  const MotionStatistics cc =
      run_config.empty() ? MotionStatistics{} : motionStatistics(run_config);
  for (const Row& row : kRows) {
    md += std::string("| ") + row.name + " | " + number(row.get(target)) + " | " +
          number(row.get(fit.simulated)) + " | " + number(row.get(start_sim));
    if (!run_fitted.empty()) md += " | " + number(row.get(cf)) + " | " + number(row.get(cc));
    md += " |\n";
  }
  writeFileAtomically(out.file("table.md"), md);

  // Spectra and series for the plot.
  {
    OutputFile f(out.file("spectrum.csv"));
    f.write("frequency_hz,recorded,model_fitted,cosim_fitted,cosim_configured\n");
    for (std::size_t k = 0; k < target.psd_frequency_hz.size(); ++k)
      f.print("%.4f,%.6g,%.6g,%.6g,%.6g\n", target.psd_frequency_hz[k], target.psd_deg2_per_hz[k],
              fit.simulated.psd_deg2_per_hz[k],
              cf.psd_deg2_per_hz.empty() ? NAN : cf.psd_deg2_per_hz[k],
              cc.psd_deg2_per_hz.empty() ? NAN : cc.psd_deg2_per_hz[k]);
    f.close();
  }
  writeSeries(
      out.file("series.csv"),
      {{"recorded", &recorded}, {"cosim_fitted", &run_fitted}, {"cosim_configured", &run_config}});
  if (r.plot) {
    const int rc = runPythonScript("plot_driver_calibration.py", {out.file("series.csv").string(),
                                                                  out.file("spectrum.csv").string(),
                                                                  out.file("motion.png").string()});
    if (rc != 0)
      std::cerr << "cosim calibrate-driver: warning: plot_driver_calibration.py failed (exit " << rc
                << "); motion.png not written\n";
  }
  throwIfInterrupted();
  out.commit();
  std::printf("%s\ncosim calibrate-driver: wrote %s (fit.json, fitted.ini, table.md)\n", md.c_str(),
              out.target().c_str());
}

int calibrateDriverMain(int argc, char** argv) {
  namespace po = boost::program_options;
  CalibrateDriverRequest r;
  std::string config_file;
  std::vector<std::string> sets;
  po::options_description desc("cosim calibrate-driver");
  desc.add_options()("help,h", "show this help")(
      "dir", po::value<std::vector<std::string>>(&r.dirs)->composing(),
      "recorded trajectory: an export in the authors' format or a cosim run directory "
      "(repeatable)")("config", po::value<std::string>(&config_file),
                      "scenario .ini: the driver to start from and the validation runs' scenario "
                      "(default: the default scenario)")(
      "set", po::value<std::vector<std::string>>(&sets)->composing(),
      "override a config key: --set key=value (repeatable)")(
      "out", po::value<std::string>(&r.out_dir), "output directory (created)")(
      "overwrite", po::bool_switch(&r.overwrite), "replace an earlier cosim result at --out")(
      "fit-seeds", po::value<int>(&r.fit_seeds)->default_value(64),
      "simulated trajectories per evaluation of the fit, >= 1")(
      "validation-seeds", po::value<int>(&r.validation_seeds)->default_value(10),
      "full co-simulation runs per driver (fitted, configured), >= 0")("no-plot",
                                                                       "do not draw motion.png");
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(desc).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: cosim calibrate-driver --dir DIR [--dir DIR...] --out OUT [options]\n\n"
              << desc
              << "\nFits driver.control_noise_sd, driver.control_noise_corr_time_s and\n"
                 "driver.neuromuscular_lag_s to the recorded trajectories' motion statistics\n"
                 "(docs/driver_model.md \"Calibration\").\n";
    return 0;
  }
  po::notify(vm);
  r.plot = vm.count("no-plot") == 0;
  if (config_file.empty()) config_file = defaultScenarioIni().string();
  const CosimConfig config = loadCosimConfig(config_file, sets);
  InterruptScope interrupts;
  runCalibrateDriver(config, r);
  return 0;
}

}  // namespace canyon::cosim
