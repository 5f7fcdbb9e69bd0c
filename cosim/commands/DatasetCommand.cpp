#include "cosim/commands/DatasetCommand.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "channel/radio/BeamPlan.h"
#include "channel/radio/Ura.h"
#include "cosim/config/EgoRoute.h"
#include "cosim/config/SeedSequence.h"
#include "cosim/config/ValueList.h"
#include "cosim/jobs/Interrupt.h"
#include "cosim/jobs/JobRunner.h"
#include "cosim/records/OutputCommit.h"
#include "cosim/records/OutputFile.h"
#include "cosim/records/TrajectoryFile.h"
#include "cosim/sumo/CoSimulation.h"
#include "cosim/sumo/NetFile.h"
#include "driver_model/LanePolyline.h"

namespace canyon::cosim {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxTrajectories = 9999;  // four-digit group and directory names
/// Clearance kept between the ego's body and either end of its lane over the whole run, m.
constexpr double kLaneEndMargin_m = 5.0;

std::string groupName(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", index);
  return buf;
}

std::string formatX(double x_m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", x_m);
  return buf;
}

/// The planned trajectory's --set list (the user's first, ours last so that ours win).
std::vector<std::string> trajectoryOverrides(const std::vector<std::string>& user,
                                             std::uint64_t seed, double start_x_m,
                                             const std::string& lane, const std::string& speed_kmh,
                                             const std::string& start_key) {
  std::vector<std::string> o = user;
  if (!lane.empty()) o.push_back("ego.lane=" + lane);
  if (!speed_kmh.empty()) o.push_back("ego.speed_kmh=" + speed_kmh);
  o.push_back("run.seed=" + std::to_string(seed));
  o.push_back(start_key + "=" + formatX(start_x_m));
  return o;
}

/// Uniform in [0, 1) from 53 bits of splitMix64(seed + salt).
double uniformOf(std::uint64_t seed, std::uint64_t salt) {
  return static_cast<double>(splitMix64(seed + salt) >> 11) * 0x1.0p-53;
}

std::string datasetComment(const DatasetRequest& r, const DatasetPlan& plan) {
  std::string c = "\n# cosim dataset --trajectories " + std::to_string(plan.trajectories.size()) +
                  " --test-trajectories " + std::to_string(plan.num_test_trajectories) +
                  (r.lanes.empty() ? "" : " --lanes " + r.lanes) +
                  (r.speeds_kmh.empty() ? "" : " --speeds " + r.speeds_kmh) +
                  " (ego.start_x_m uniform in [" + formatX(plan.start_x_min_m) + ", " +
                  formatX(plan.start_x_max_m) +
                  "] m; run.seed = streamSeed(run.seed, kDatasetStream, index))\n";
  for (const std::string& s : r.overrides) c += "# --set " + s + "\n";
  return c;
}

}  // namespace

bool DatasetRequest::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (config_file.empty()) return fail("--config FILE is required");
  if (out_file.empty()) return fail("--out FILE.h5 is required");
  if (num_trajectories < 1 || num_trajectories > kMaxTrajectories)
    return fail("--trajectories " + std::to_string(num_trajectories) + ": allowed [1, " +
                std::to_string(kMaxTrajectories) + "]");
  if (num_test_trajectories < -1 || num_test_trajectories > num_trajectories)
    return fail("--test-trajectories " + std::to_string(num_test_trajectories) +
                ": allowed [0, --trajectories = " + std::to_string(num_trajectories) + "]");
  if (jobs < 0) return fail("--jobs " + std::to_string(jobs) + ": allowed >= 0 (0 = cores)");
  const bool has_min = !std::isnan(start_x_min_m), has_max = !std::isnan(start_x_max_m);
  if ((has_min && !std::isfinite(start_x_min_m)) || (has_max && !std::isfinite(start_x_max_m)))
    return fail("--start-x-min/--start-x-max: must be finite");
  if (has_min && has_max && !(start_x_min_m <= start_x_max_m))
    return fail("--start-x-min " + formatX(start_x_min_m) + " > --start-x-max " +
                formatX(start_x_max_m));
  for (const std::string& s : overrides) {
    const std::string key = s.substr(0, s.find('='));
    if (key == "ego.start_x_m" || key == "ego.start_s_m")
      return fail("--set " + key + ": chosen per trajectory; use --start-x-min/--start-x-max");
    if (key == "ego.lane" && !lanes.empty())
      return fail("--set ego.lane together with --lanes: give one of them");
    if (key == "ego.speed_kmh" && !speeds_kmh.empty())
      return fail("--set ego.speed_kmh together with --speeds: give one of them");
  }
  return true;
}

namespace {
/// The route lane's start coordinate at arc length s: x on a straight road along +x (the alias
/// ego.start_x_m), else s itself (ego.start_s_m).
struct StartCoordinate {
  RouteLane lane;
  driver::LanePolyline line;
  bool in_x;
  double at(double s) const { return in_x ? line.pointAt(s).x() : s; }
  const char* key() const { return in_x ? "ego.start_x_m" : "ego.start_s_m"; }
};
StartCoordinate startCoordinate(const CosimConfig& config) {
  RouteLane lane = egoRouteLane(config);
  driver::LanePolyline line(lane.shape_m);
  const bool in_x = isStraightAlongX(lane);
  return {std::move(lane), std::move(line), in_x};
}
double routeSpeedMps(const RouteLane& lane) {
  double v = 0.0;
  for (const RouteLanePiece& p : lane.pieces) v = std::max(v, p.speed_mps);
  return v;
}
}  // namespace

StartRange egoStartRange(const CosimConfig& config) {
  const StartCoordinate start = startCoordinate(config);
  const driver::LanePolyline& line = start.line;
  const double v_mps = std::max(config.ego.speed_kmh / 3.6, routeSpeedMps(start.lane));
  const double travel_m = v_mps * config.run.duration_s;
  const double half_m = 0.5 * config.ego.length_m;
  const double s_min = half_m + kLaneEndMargin_m;
  const double s_max = line.length() - half_m - travel_m - kLaneEndMargin_m;
  if (s_max < s_min) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "run.duration_s = %g: a run of %.1f m at %.1f km/h does not fit on lane %d "
                  "(%.1f m); allowed run.duration_s <= %.2f s",
                  config.run.duration_s, travel_m, v_mps * 3.6, config.ego.lane, line.length(),
                  (line.length() - 2 * half_m - 2 * kLaneEndMargin_m) / v_mps);
    throw ConfigError(buf);
  }
  const double x0 = start.at(s_min), x1 = start.at(s_max);
  return {std::min(x0, x1), std::max(x0, x1), start.key()};
}

StartRange egoCoveredStartRange(const CosimConfig& config) {
  const StartRange lane = egoStartRange(config);
  const StartCoordinate start = startCoordinate(config);
  const driver::LanePolyline& line = start.line;
  const double v_mps = std::max(config.ego.speed_kmh / 3.6, routeSpeedMps(start.lane));
  const double travel_m = v_mps * config.run.duration_s;
  const double sector_rad = config.bs_sector.beamOptions().bs_az_max_rad;
  const Eigen::Vector2d bs = config.bs.position_world_m.head<2>();
  auto covered = [&](double s) {
    const Eigen::Vector2d d = line.pointAt(s) - bs;
    return std::abs(radio::wrapToPi(std::atan2(d.y(), d.x()) - config.bs.boresight_az_world_rad)) <=
           sector_rad;
  };
  // Scan the lane's start positions in 0.1 m steps; the run's both ends and every 0.1 m
  // between them along the route must be covered (on a curved route the sector's convexity
  // does not make the ends enough).
  constexpr double kStep_m = 0.1;
  auto whole_run_covered = [&](double s) {
    if (!covered(s) || !covered(s + travel_m)) return false;
    for (double u = s + kStep_m; u < s + travel_m; u += kStep_m)
      if (!covered(u)) return false;
    return true;
  };
  double lo = NAN, hi = NAN;
  for (double s = 0.0; s + travel_m <= line.length(); s += kStep_m) {
    const double x = start.at(s);
    if (x < lane.min_x_m || x > lane.max_x_m) continue;
    if (!whole_run_covered(s)) continue;
    if (std::isnan(lo)) lo = x;
    hi = x;
  }
  if (std::isnan(lo))
    throw ConfigError("no start on lane " + std::to_string(config.ego.lane) + " keeps a run of " +
                      formatX(travel_m) +
                      " m inside the BS sector; shorten run.duration_s or give --start-x-min "
                      "and --start-x-max");
  return {std::min(lo, hi), std::max(lo, hi), start.key()};
}

DatasetPlan planDataset(const DatasetRequest& request) {
  std::string why;
  if (!request.IsValid(&why)) throw ConfigError(why);
  const fs::path parent = fs::absolute(request.out_file).parent_path();
  if (!fs::is_directory(parent))
    throw ConfigError("--out " + request.out_file.string() + ": directory " + parent.string() +
                      " does not exist");
  if (fs::is_directory(request.out_file))
    throw ConfigError("--out " + request.out_file.string() + ": is a directory, expected a file");
  if (fs::exists(request.out_file) && !request.overwrite)
    throw ConfigError("--out " + request.out_file.string() +
                      ": exists; pass --overwrite to replace it, or choose another file");

  DatasetPlan plan;
  const CosimConfig base =
      loadCosimConfig(request.config_file, request.overrides, &plan.effective_ini);
  const std::vector<std::string> lanes =
      request.lanes.empty() ? std::vector<std::string>{""}
                            : parseValues("--lanes", request.lanes, ValueKind::kInt);
  const std::vector<std::string> speeds =
      request.speeds_kmh.empty() ? std::vector<std::string>{""}
                                 : parseValues("--speeds", request.speeds_kmh, ValueKind::kReal);
  // The start range of every lane and speed: by default where the BS sector covers the whole
  // run; explicit bounds may use the whole lane.
  const bool explicit_range =
      !std::isnan(request.start_x_min_m) || !std::isnan(request.start_x_max_m);
  std::map<std::pair<std::string, std::string>, StartRange> ranges;
  for (const std::string& lane : lanes) {
    for (const std::string& speed : speeds) {
      std::vector<std::string> o = request.overrides;
      if (!lane.empty()) o.push_back("ego.lane=" + lane);
      if (!speed.empty()) o.push_back("ego.speed_kmh=" + speed);
      const CosimConfig c = loadCosimConfig(request.config_file, o);
      const StartRange range = egoStartRange(c);
      const StartRange fallback = explicit_range ? range : egoCoveredStartRange(c);
      StartRange chosen;
      chosen.min_x_m = std::isnan(request.start_x_min_m) ? fallback.min_x_m : request.start_x_min_m;
      chosen.max_x_m = std::isnan(request.start_x_max_m) ? fallback.max_x_m : request.start_x_max_m;
      const std::string allowed = ": allowed [" + formatX(range.min_x_m) + ", " +
                                  formatX(range.max_x_m) + "] m (the whole run stays on lane " +
                                  std::to_string(c.ego.lane) + ")";
      if (chosen.min_x_m < range.min_x_m || chosen.min_x_m > range.max_x_m)
        throw ConfigError("--start-x-min " + formatX(chosen.min_x_m) + allowed);
      if (chosen.max_x_m < range.min_x_m || chosen.max_x_m > range.max_x_m)
        throw ConfigError("--start-x-max " + formatX(chosen.max_x_m) + allowed);
      if (!(chosen.min_x_m <= chosen.max_x_m))
        throw ConfigError("--start-x-min " + formatX(chosen.min_x_m) + " > --start-x-max " +
                          formatX(chosen.max_x_m));
      ranges[{lane, speed}] = chosen;
    }
  }
  plan.start_x_min_m = std::numeric_limits<double>::infinity();
  plan.start_x_max_m = -std::numeric_limits<double>::infinity();
  for (const auto& [key, r] : ranges) {
    plan.start_x_min_m = std::min(plan.start_x_min_m, r.min_x_m);
    plan.start_x_max_m = std::max(plan.start_x_max_m, r.max_x_m);
  }
  const int n = request.num_trajectories;
  plan.num_test_trajectories =
      request.num_test_trajectories >= 0 ? request.num_test_trajectories : n / 4;
  for (int i = 0; i < n; ++i) {
    DatasetTrajectory t;
    t.index = i;
    t.seed = streamSeed(base.run.seed, kDatasetStream, static_cast<std::uint64_t>(i));
    const auto pick = [&](const std::vector<std::string>& v, std::uint64_t salt) {
      const auto k = static_cast<std::size_t>(uniformOf(t.seed, salt) * v.size());
      return v[std::min(k, v.size() - 1)];
    };
    t.lane = pick(lanes, 1);
    t.speed_kmh = pick(speeds, 2);
    const StartRange& r = ranges.at({t.lane, t.speed_kmh});
    // Uniform in [0, 1) from the trajectory's own seed (53 bits), then 1 mm steps.
    const double u = uniformOf(t.seed, 0);
    const double x = r.min_x_m + u * (r.max_x_m - r.min_x_m);
    t.start_x_m = std::clamp(std::round(x * 1000.0) / 1000.0, r.min_x_m, r.max_x_m);
    t.split = i >= n - plan.num_test_trajectories ? "test" : "train";
    t.overrides =
        trajectoryOverrides(request.overrides, t.seed, t.start_x_m, t.lane, t.speed_kmh, r.key);
    plan.trajectories.push_back(std::move(t));
  }
  // Every trajectory's configuration must load before any worker starts.
  for (const DatasetTrajectory& t : plan.trajectories)
    (void)loadCosimConfig(request.config_file, t.overrides);
  return plan;
}

void runDataset(const DatasetRequest& request) {
  const DatasetPlan plan = planDataset(request);
  const fs::path out = fs::absolute(request.out_file).lexically_normal();
  // The commit replaces only what is there now (and that only with --overwrite).
  const OutputSnapshot before = OutputSnapshot::of(out);
  const fs::path work = out.string() + ".partial.d";
  const std::string config_file = fs::absolute(request.config_file).string();
  std::error_code ec;
  fs::create_directories(work, ec);
  if (ec) throw std::runtime_error(work.string() + ": cannot create: " + ec.message());

  std::vector<Job> jobs;
  for (const DatasetTrajectory& t : plan.trajectories) {
    Job job;
    job.id = groupName(t.index);
    job.args = {"run", "--config", config_file};
    for (const std::string& s : t.overrides) {
      job.args.push_back("--set");
      job.args.push_back(s);
    }
    job.result_dir = work / job.id;
    // Only incomplete job folders are run again (JobRunner): they may be replaced.
    job.args.push_back("--overwrite");
    job.args.push_back("--out");
    job.args.push_back(job.result_dir.string());
    jobs.push_back(std::move(job));
  }
  JobRunnerOptions options;
  options.jobs = request.jobs;
  options.executable = request.executable;
  options.log_dir = work / "logs";
  options.progress = request.quiet ? nullptr : &std::cerr;
  options.progress_terminal = ::isatty(STDERR_FILENO) != 0;
  if (!request.quiet)
    std::printf("cosim dataset: %zu trajectories (%d test), ego.start_x_m in [%s, %s] m -> %s\n",
                plan.trajectories.size(), plan.num_test_trajectories,
                formatX(plan.start_x_min_m).c_str(), formatX(plan.start_x_max_m).c_str(),
                out.c_str());
  std::fflush(stdout);
  const std::vector<JobOutcome> outcomes = runJobs(jobs, options);

  // Gather: every trajectory must have run to its end with the planned configuration.
  std::vector<std::string> failures;
  bool interrupted = false;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    interrupted = interrupted || outcomes[i].interrupted;
    if (!outcomes[i].ok)
      failures.push_back("trajectory " + outcomes[i].id + " (seed " +
                         std::to_string(plan.trajectories[i].seed) + ", start x " +
                         formatX(plan.trajectories[i].start_x_m) + " m): " + outcomes[i].message);
  }
  const std::string keep_note = "; the finished trajectories are kept in " + work.string() +
                                " (worker logs in logs/): rerun the same command to resume, or "
                                "remove that directory";
  if (interrupted && interruptSignal() != 0) {
    std::fprintf(stderr, "cosim dataset: %s not written%s\n", out.string().c_str(),
                 keep_note.c_str());
    throw Interrupted(interruptSignal());
  }
  if (!failures.empty()) {
    for (const std::string& f : failures) std::fprintf(stderr, "cosim dataset: %s\n", f.c_str());
    throw std::runtime_error(std::to_string(failures.size()) + " of " +
                             std::to_string(outcomes.size()) + " trajectories " +
                             (interrupted ? "interrupted or failed" : "failed") + ", " +
                             out.string() + " not written" + keep_note);
  }

  const fs::path staged = stagingPathOf(out);
  TrajectoryFileWriter writer(staged, plan.effective_ini + datasetComment(request, plan));
  for (std::size_t i = 0; i < plan.trajectories.size(); ++i) {
    const DatasetTrajectory& t = plan.trajectories[i];
    const fs::path records = jobs[i].result_dir / "records.h5";
    std::vector<TrajectoryRecord> read = readTrajectoryFile(records);
    if (read.size() != 1)
      throw std::runtime_error(records.string() + ": " + std::to_string(read.size()) +
                               " trajectories, expected 1");
    TrajectoryRecord& r = read.front();
    std::string expected_ini;
    (void)loadCosimConfig(request.config_file, t.overrides, &expected_ini);
    if (r.config_ini != expected_ini || r.seed != t.seed ||
        std::abs(r.start_x_m - t.start_x_m) > 1e-9)
      throw std::runtime_error(records.string() +
                               ": made with another configuration than this command's "
                               "trajectory " +
                               jobs[i].id + " (a leftover of an earlier command?); remove " +
                               work.string() + " and rerun");
    if (r.end != toString(RunEnd::kCompleted) && r.end != toString(RunEnd::kEgoArrived))
      throw std::runtime_error("trajectory " + jobs[i].id + ": the run stopped early (" + r.end +
                               "), " + out.string() + " not written" + keep_note);
    r.index = t.index;
    r.split = t.split;
    writer.write(r);
    if (!request.quiet)
      std::printf("  %s %-5s seed %20llu  start x %8s m  %4zu steps  %-11s %s\n",
                  jobs[i].id.c_str(), t.split.c_str(), static_cast<unsigned long long>(t.seed),
                  formatX(t.start_x_m).c_str(), r.steps.size(), r.end.c_str(),
                  outcomes[i].skipped
                      ? "(reused)"
                      : (std::to_string(std::lround(outcomes[i].seconds)) + " s").c_str());
  }
  try {
    writer.close();
  } catch (const WriteError& e) {
    throw WriteError(out, e.reason());  // name the file the user asked for
  }
  try {
    commitOutput(staged, out, before, request.overwrite);
  } catch (const OutputConflict&) {
    throw;  // the trajectories stay in `work` too
  } catch (...) {
    fs::remove(staged, ec);
    throw;
  }
  fs::remove_all(work, ec);
  if (!request.quiet) std::printf("cosim dataset: wrote %s\n", out.c_str());
}

}  // namespace canyon::cosim
