// cosim: the command line. Every subcommand reads a scenario .ini (--config), takes --set
// key=value overrides and writes into --out DIR. Errors become one message and a non-zero exit.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <boost/program_options.hpp>

#include "cosim/commands/CalibrateDriverCommand.h"
#include "cosim/commands/DatasetCommand.h"
#include "cosim/commands/EvaluateNetsCommand.h"
#include "cosim/commands/ImportCommand.h"
#include "cosim/commands/ReportCommand.h"
#include "cosim/commands/RunCommand.h"
#include "cosim/commands/SweepCommand.h"
#include "cosim/commands/TraceCommand.h"
#include "cosim/commands/TraceCompareCommand.h"
#include "cosim/commands/TrainCommand.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/config/ResourcePaths.h"
#include "cosim/jobs/Interrupt.h"
#include "cosim/records/OutputCommit.h"
#include "cosim/records/Provenance.h"

namespace po = boost::program_options;
using namespace canyon::cosim;

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitRunStopped = 3;

const char* kUsage =
    "usage: cosim <command> [options]\n"
    "\n"
    "commands:\n"
    "  run     one closed-loop run of a scenario\n"
    "  import  replay an external ray-traced trajectory through the radio (and tracker)\n"
    "  trace   the traced paths of one ego pose (CSV on stdout, optional PNG top view)\n"
    "  dataset N trajectories (truth + estimates) into one HDF5 file (docs/dataset.md)\n"
    "  sweep   a grid of runs over speed, lane, density, truck share, seed (local or a job list)\n"
    "  run-job one job of a job list (`cosim sweep --emit-jobs`), e.g. as a Slurm array task\n"
    "  merge   a sweep's summaries into DIR/sweep.csv and DIR/sweep.json\n"
    "  report  DIR/report.md with tables and plots of a sweep or a run directory\n"
    "  train   train VO-ChAT / VP-ChAT on a dataset (`cosim train vo|vp --data F.h5 --out M`)\n"
    "  evaluate-nets  the trained nets on a dataset's test trajectories vs WLS / EKF / UKF\n"
    "  calibrate-driver  fit the driver model's noise to recorded trajectories\n"
    "\n"
    "`cosim <command> --help` lists the command's options; `cosim --version` the build's\n"
    "version, source commit, build type, compiler and instruction set.\n";

struct CommonArgs {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  bool overwrite = false;
};

void addCommon(po::options_description* desc, CommonArgs* a, bool needs_out,
               bool overwritable = true) {
  desc->add_options()("help,h", "show this help")("config", po::value<std::string>(&a->config),
                                                  "scenario .ini file")(
      "set", po::value<std::vector<std::string>>(&a->sets)->composing(),
      "override a config key: --set key=value (repeatable)");
  if (needs_out && !overwritable)
    desc->add_options()("out", po::value<std::string>(&a->out), "output directory (created)");
  if (needs_out && overwritable)
    desc->add_options()("out", po::value<std::string>(&a->out),
                        "output directory (created; an existing one must be empty, or an "
                        "earlier cosim result with --overwrite)")(
        "overwrite", po::bool_switch(&a->overwrite),
        "replace an earlier cosim result at --out (never a directory cosim did not write)");
}

/// Parses the options of a subcommand; returns false when --help was printed.
bool parse(int argc, char** argv, const po::options_description& desc, const std::string& name,
           const std::string& extra_help) {
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(desc).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: cosim " << name << " [options]\n\n" << desc << extra_help;
    return false;
  }
  po::notify(vm);
  return true;
}

std::string configKeysHelp() {
  CosimConfig defaults;
  ConfigSchema schema = makeConfigSchema(&defaults);
  return "\nconfig keys (.ini sections and --set):\n" + schema.describe();
}

int runCmd(int argc, char** argv) {
  CommonArgs a;
  po::options_description desc("cosim run");
  addCommon(&desc, &a, true);
  if (!parse(argc, argv, desc, "run", configKeysHelp())) return 0;
  if (a.out.empty()) throw ConfigError("--out DIR is required");
  if (a.config.empty()) throw ConfigError("--config FILE is required");
  std::string effective;
  const CosimConfig config = loadCosimConfig(a.config, a.sets, &effective);
  InterruptScope interrupts;
  const RunResult r = runScenario(config, effective, {a.out, a.overwrite, false});
  if (!r.ok) {
    std::fprintf(stderr, "cosim run: stopped: %s (records up to step %d kept in %s)\n",
                 r.end_message.c_str(), r.steps - 1, a.out.c_str());
    return kExitRunStopped;
  }
  return 0;
}

int traceCmd(int argc, char** argv) {
  CommonArgs a;
  TraceRequest request;
  std::string at;
  po::options_description desc("cosim trace");
  addCommon(&desc, &a, true);
  TraceCompareRequest compare;
  desc.add_options()("at", po::value<std::string>(&at),
                     "ego pose X,Y,HEADING_DEG (centre, degrees CCW from +x)")(
      "compare", po::value<std::string>(&compare.dir),
      "instead of --at: trace at the ego poses of an export in the authors' format (e.g. "
      "data/authors_raytrace/ds1) and print our channel statistics beside theirs "
      "(docs/ray_tracer.md); --out DIR gets comparison.md, comparison.csv, samples.csv")(
      "every", po::value<int>(&compare.every)->default_value(1),
      "with --compare: every Nth snapshot, N >= 1")(
      "export-tx-power-dbm", po::value<double>(&compare.export_tx_power_dbm)->default_value(0.0),
      "with --compare: the transmit power the export's path powers refer to [dBm]")(
      "order", po::value<int>(&request.order),
      "reflection order 0..3 (default raytrace.max_order)")(
      "scene", po::value<std::string>(&request.scene_file),
      "buildings file instead of the scenario's (SUMO polygons with height and material)")(
      "traffic", po::value<std::string>(&request.traffic_file),
      "vehicles as CSV: a run's traffic.csv, or columns id,type,x_m,y_m,heading_deg,length_m,"
      "width_m,height_m")("step", po::value<int>(&request.traffic_step),
                          "the step of --traffic to use")(
      "plot", po::value<std::string>(&request.plot_file), "write a top-view PNG");
  if (!parse(argc, argv, desc, "trace", configKeysHelp())) return 0;
  if (!compare.dir.empty()) {
    if (!at.empty()) throw ConfigError("--at and --compare exclude each other");
    compare.out_dir = a.out;
    compare.overwrite = a.overwrite;
    std::string effective;
    const CosimConfig config = loadCosimConfig(a.config, a.sets, &effective);
    runTraceCompare(config, effective, compare);
    return 0;
  }
  if (at.empty()) throw ConfigError("--at X,Y,HEADING_DEG (or --compare DIR) is required");
  parsePose(at, &request);
  request.out_dir = a.out;
  request.overwrite = a.overwrite;
  std::string effective;
  const CosimConfig config = loadCosimConfig(a.config, a.sets, &effective);
  runTrace(config, effective, request);
  return 0;
}

int datasetCmd(int argc, char** argv) {
  CommonArgs a;
  DatasetRequest r;
  std::string out;
  po::options_description desc("cosim dataset");
  addCommon(&desc, &a, false);
  desc.add_options()("out", po::value<std::string>(&out), "the dataset file FILE.h5 (written)")(
      "overwrite", po::bool_switch(&r.overwrite), "replace an existing FILE.h5")(
      "trajectories", po::value<int>(&r.num_trajectories)->default_value(32),
      "number of trajectories N, [1, 9999]")(
      "test-trajectories", po::value<int>(&r.num_test_trajectories)->default_value(-1),
      "the last K trajectories are the test split, [0, N] (default N / 4: 8 of 32)")(
      "jobs,j", po::value<int>(&r.jobs)->default_value(0),
      "parallel worker processes (0 = the number of cores)")(
      "start-x-min", po::value<double>(&r.start_x_min_m),
      "lowest start [m]: ego.start_x_m on a straight single-edge road along +x, else "
      "ego.start_s_m along the route (default: the lowest start whose whole run the BS sector "
      "covers, 67.2 m for the default scenario; allowed down to the lane's start + 5 m)")(
      "start-x-max", po::value<double>(&r.start_x_max_m),
      "highest start [m], as --start-x-min (default: the highest start whose whole run the BS "
      "sector covers, 131.2 m; allowed up to where the run still ends 5 m before the lane's "
      "end)")("lanes", po::value<std::string>(&r.lanes),
              "ego lanes L1,L2,... to draw from, one per trajectory (default: ego.lane)")(
      "speeds", po::value<std::string>(&r.speeds_kmh),
      "ego desired speeds [km/h] V1,V2,... to draw from (default: ego.speed_kmh)");
  if (!parse(argc, argv, desc, "dataset",
             "\nEach trajectory is one `cosim run` (own run.seed, random ego.start_x_m, and with "
             "--lanes / --speeds a\nrandom lane and speed) in a worker process, into "
             "FILE.h5.partial.d/; a rerun reuses finished trajectories. "
             "Layout: docs/dataset.md.\n"))
    return 0;
  r.config_file = a.config;
  r.overrides = a.sets;
  r.out_file = out;
  runDataset(r);
  return 0;
}

int importCmd(int argc, char** argv) {
  CommonArgs a;
  ImportRequest request;
  po::options_description desc("cosim import");
  addCommon(&desc, &a, true);
  desc.add_options()("format",
                     po::value<std::string>(&request.format)->default_value("authors-raytrace"),
                     "export format: authors-raytrace (data/authors_raytrace/README.md)")(
      "dir", po::value<std::string>(&request.dir)->required(), "the export's directory")(
      "export-tx-power-dbm", po::value<double>(&request.export_tx_power_dbm)->default_value(0.0),
      "transmit power the export's path powers refer to [dBm]");
  if (!parse(argc, argv, desc, "import", configKeysHelp())) return 0;
  if (a.out.empty()) throw ConfigError("--out DIR is required");
  // The default scenario supplies the radio, the arrays and the tracker.
  if (a.config.empty()) a.config = defaultScenarioIni().string();
  const CosimConfig config = loadCosimConfig(a.config, a.sets);
  InterruptScope interrupts;
  runImport(config, request, {a.out, a.overwrite, false});
  return 0;
}

int sweepCmd(int argc, char** argv) {
  CommonArgs a;
  SweepRequest r;
  po::options_description desc("cosim sweep");
  addCommon(&desc, &a, true, /*overwritable=*/false);
  desc.add_options()("speeds", po::value<std::string>(&r.speeds),
                     "ego desired speeds [km/h] V1,V2,... -> ego.speed_kmh")(
      "lanes", po::value<std::string>(&r.lanes), "ego lanes L1,L2,... -> ego.lane")(
      "densities", po::value<std::string>(&r.densities),
      "traffic densities [veh/km/lane] -> traffic.density_veh_per_km_per_lane")(
      "truck-shares", po::value<std::string>(&r.truck_shares),
      "truck shares [0, 1] -> traffic.truck_share")("seeds", po::value<std::string>(&r.seeds),
                                                    "seeds S1,S2,... -> run.seed")(
      "axis", po::value<std::vector<std::string>>(&r.extra_axes)->composing(),
      "any other key as an axis: --axis KEY=V1,V2,... (repeatable)")(
      "jobs,j", po::value<int>(&r.jobs)->default_value(0),
      "parallel worker processes (0 = the number of cores)")(
      "emit-jobs", po::value<std::string>(&r.emit_jobs),
      "write the job list to FILE (for `cosim run-job`) and run nothing");
  if (!parse(argc, argv, desc, "sweep",
             "\nJobs go to DIR/jobs/<id>/; finished jobs are skipped "
             "on a rerun. See docs/sweeps.md.\n"))
    return 0;
  r.config = a.config;
  r.sets = a.sets;
  r.out = a.out;
  return runSweep(r);
}

int runJobCmd(int argc, char** argv) {
  std::string file;
  int index = -1;
  bool count = false;
  po::options_description desc("cosim run-job");
  desc.add_options()("help,h", "show this help")("jobs-file", po::value<std::string>(&file),
                                                 "the job list (cosim sweep --emit-jobs FILE)")(
      "index", po::value<int>(&index), "the job, 0-based (default: $SLURM_ARRAY_TASK_ID when set)")(
      "count", po::bool_switch(&count), "print the number of jobs and exit");
  po::positional_options_description pos;
  pos.add("jobs-file", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(desc).positional(pos).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: cosim run-job FILE --index I\n\n" << desc;
    return 0;
  }
  po::notify(vm);
  if (file.empty()) throw ConfigError("the job list FILE is required");
  if (count) {
    std::cout << readJobList(file).jobs.size() << "\n";
    return 0;
  }
  if (!vm.count("index")) {
    const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
    if (!task) throw ConfigError("--index I is required (or SLURM_ARRAY_TASK_ID)");
    try {
      index = std::stoi(task);
    } catch (const std::exception&) {
      throw ConfigError(std::string("SLURM_ARRAY_TASK_ID = '") + task + "': not an integer");
    }
  }
  return runJobFromList(file, index, "");
}

int mergeCmd(int argc, char** argv) {
  std::string dir;
  po::options_description desc("cosim merge");
  desc.add_options()("help,h", "show this help")("dir", po::value<std::string>(&dir),
                                                 "the sweep directory");
  po::positional_options_description pos;
  pos.add("dir", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(desc).positional(pos).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: cosim merge DIR   (exit 1 when jobs failed or are missing)\n\n" << desc;
    return 0;
  }
  po::notify(vm);
  if (dir.empty()) throw ConfigError("the sweep directory DIR is required");
  return mergeSweep(dir).complete() ? 0 : 1;
}

int reportCmd(int argc, char** argv) {
  ReportRequest r;
  std::string dir, script;
  po::options_description desc("cosim report");
  desc.add_options()("help,h", "show this help")("dir", po::value<std::string>(&dir),
                                                 "a sweep directory or a run directory")(
      "trajectory", po::value<std::string>(&r.trajectory),
      "job id whose time series is plotted (default: the first finished job)")(
      "script", po::value<std::string>(&script), "report script (default scripts/report.py)")(
      "python", po::value<std::string>(&r.python)->default_value(r.python),
      "python interpreter with matplotlib");
  po::positional_options_description pos;
  pos.add("dir", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(desc).positional(pos).run(), vm);
  if (vm.count("help")) {
    std::cout << "usage: cosim report DIR   (writes DIR/report.md and DIR/report/*.png)\n\n"
              << desc;
    return 0;
  }
  po::notify(vm);
  if (dir.empty()) throw ConfigError("DIR is required");
  r.dir = dir;
  r.script = script;
  return runReport(r);
}

}  // namespace

int main(int argc, char** argv) {
  // Eigen would parallelise large products itself with OpenMP outside our parallel regions,
  // making results depend on the thread count; parallelism is ours (arrays), not Eigen's.
  Eigen::setNbThreads(1);
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cout << kUsage;
    return argc < 2 ? kExitUsage : 0;
  }
  const std::string command = argv[1];
  if (command == "--version" || command == "version") {
    std::cout << versionText();
    return 0;
  }
  try {
    if (command == "run") return runCmd(argc - 1, argv + 1);
    if (command == "trace") return traceCmd(argc - 1, argv + 1);
    if (command == "import") return importCmd(argc - 1, argv + 1);
    if (command == "dataset") return datasetCmd(argc - 1, argv + 1);
    if (command == "sweep") return sweepCmd(argc - 1, argv + 1);
    if (command == "run-job") return runJobCmd(argc - 1, argv + 1);
    if (command == "merge") return mergeCmd(argc - 1, argv + 1);
    if (command == "report") return reportCmd(argc - 1, argv + 1);
    if (command == "train") return trainMain(argc - 1, argv + 1);
    if (command == "evaluate-nets") return evaluateNetsMain(argc - 1, argv + 1);
    if (command == "calibrate-driver") return calibrateDriverMain(argc - 1, argv + 1);
    std::cerr << "cosim: unknown command '" << command << "'\n\n" << kUsage;
    return kExitUsage;
  } catch (const Interrupted& e) {
    std::cerr << "cosim " << command << ": " << e.what() << "; no result was committed\n";
    return 128 + e.signalNumber();
  } catch (const OutputConflict& e) {
    // Lost a race for the output name: nothing was replaced, the result is kept elsewhere.
    std::cerr << "cosim " << command << ": error: " << e.what() << "\n";
    return kExitOutputConflict;
  } catch (const ConfigError& e) {
    std::cerr << "cosim " << command << ": configuration error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const po::error& e) {
    std::cerr << "cosim " << command << ": " << e.what() << " (see cosim " << command
              << " --help)\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "cosim " << command << ": error: " << e.what() << "\n";
    return 1;
  }
}
