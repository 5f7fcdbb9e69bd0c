// `cosim sweep` and `cosim run-job`: the grid plan, the job-list format and running the jobs.
// The merge is MergeCommand.cpp.
#include "cosim/commands/SweepCommand.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "cosim/commands/SweepDirectory.h"
#include "cosim/config/ConfigSchema.h"
#include "cosim/config/CosimConfig.h"
#include "cosim/config/ValueList.h"
#include "cosim/jobs/Interrupt.h"
#include "cosim/records/OrderedJsonFile.h"
#include "cosim/records/OutputCommit.h"
#include "cosim/records/RunDirectory.h"

namespace canyon::cosim {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr int kExitRunStopped = 3;  // `cosim run`: SUMO stopped the ego; the records are kept
/// 128 + the signal that stopped the runner, as a shell reports a process killed by it.
int exitInterrupted() {
  return 128 + (interruptSignal() != 0 ? interruptSignal() : SIGINT);
}
constexpr const char* kJobListFormat = "cosim-jobs";
constexpr int kJobListVersion = 1;

struct AxisSpec {
  const char* flag;
  const char* key;
  const char* id_prefix;
  ValueKind kind;
  std::string SweepRequest::*list;
};

const AxisSpec kStandardAxes[] = {
    {"--speeds", "ego.speed_kmh", "v", ValueKind::kReal, &SweepRequest::speeds},
    {"--lanes", "ego.lane", "l", ValueKind::kInt, &SweepRequest::lanes},
    {"--densities", "traffic.density_veh_per_km_per_lane", "d", ValueKind::kReal,
     &SweepRequest::densities},
    {"--truck-shares", "traffic.truck_share", "t", ValueKind::kReal, &SweepRequest::truck_shares},
    {"--seeds", "run.seed", "s", ValueKind::kUint, &SweepRequest::seeds},
};

/// Job ids become directory names: keep them to [A-Za-z0-9._-].
std::string idSafe(std::string s) {
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')) c = '-';
  return s;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct PlannedJob {
  Job job;
  std::vector<std::pair<std::string, std::string>> sets;  ///< axis key, value
};

ordered_json jobListJson(const fs::path& dir, const fs::path& base_ini,
                         const std::vector<SweepAxis>& axes, const std::vector<PlannedJob>& jobs) {
  ordered_json root;
  root["format"] = kJobListFormat;
  root["version"] = kJobListVersion;
  root["dir"] = dir.string();
  root["base_config"] = base_ini.string();
  ordered_json axes_json = ordered_json::array();
  for (const SweepAxis& a : axes) axes_json.push_back({{"key", a.key}, {"values", a.values}});
  root["axes"] = std::move(axes_json);
  ordered_json jobs_json = ordered_json::array();
  for (const PlannedJob& p : jobs) {
    ordered_json sets = ordered_json::object();
    for (const auto& [k, v] : p.sets) sets[k] = v;
    jobs_json.push_back({{"id", p.job.id},
                         {"result_dir", p.job.result_dir.string()},
                         {"set", std::move(sets)},
                         {"args", p.job.args}});
  }
  root["jobs"] = std::move(jobs_json);
  return root;
}

/// A run SUMO stopped early (exit 3) keeps its records: a result of the scenario, not a failure.
bool isStoppedRun(const Job& job, const JobOutcome& o) {
  std::error_code ec;
  return !o.ok && !o.interrupted && o.exit_code == kExitRunStopped && !job.result_dir.empty() &&
         fs::exists(job.result_dir / "summary.json", ec);
}

/// Keeps dir/failed/<id>.json in step with the job's outcome.
void recordOutcome(const fs::path& dir, const Job& job, const JobOutcome& o) {
  if (dir.empty() || o.interrupted) return;
  const fs::path record = failureRecord(dir, job.id);
  std::error_code ec;
  if (o.ok || isStoppedRun(job, o)) {
    fs::remove(record, ec);
    return;
  }
  fs::create_directories(record.parent_path(), ec);
  ordered_json r;
  r["id"] = job.id;
  r["exit_code"] = o.exit_code;
  r["message"] = o.message;
  r["seconds"] = o.seconds;
  r["log"] = (dir / "logs" / (job.id + ".err")).string();
  writeFileAtomically(record, jsonFileText(r));
}

}  // namespace

const std::vector<std::string>& standardAxisKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const AxisSpec& a : kStandardAxes) k.push_back(a.key);
    return k;
  }();
  return keys;
}

std::vector<SweepAxis> sweepAxes(const SweepRequest& request) {
  std::vector<SweepAxis> axes;
  for (const AxisSpec& spec : kStandardAxes) {
    const std::string& text = request.*(spec.list);
    if (text.empty()) continue;
    axes.push_back({spec.key, spec.id_prefix, parseValues(spec.flag, text, spec.kind)});
  }
  CosimConfig defaults;
  const ConfigSchema schema = makeConfigSchema(&defaults);
  for (const std::string& a : request.extra_axes) {
    const std::size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("--axis '" + a + "': expected KEY=V1,V2,...");
    const std::string key = trim(a.substr(0, eq));
    if (!schema.hasKey(key))
      throw ConfigError("--axis '" + a + "': unknown key '" + key +
                        "' (see `cosim run --help` for the keys)");
    const std::size_t dot = key.find('.');
    axes.push_back({key, key.substr(dot + 1),
                    parseValues("--axis " + key, a.substr(eq + 1), ValueKind::kText)});
  }
  std::set<std::string> keys;
  for (const SweepAxis& ax : axes)
    if (!keys.insert(ax.key).second) throw ConfigError("sweep: '" + ax.key + "' is swept twice");
  return axes;
}

int runSweep(const SweepRequest& request) {
  if (request.out.empty()) throw ConfigError("cosim sweep: --out DIR is required");
  if (request.jobs < 0)
    throw ConfigError("--jobs " + std::to_string(request.jobs) +
                      ": allowed >= 0 (0 = the number of cores)");
  const std::vector<SweepAxis> axes = sweepAxes(request);
  for (const std::string& kv : request.sets) {
    const std::string key = trim(kv.substr(0, kv.find('=')));
    for (const SweepAxis& a : axes)
      if (a.key == key)
        throw ConfigError("--set '" + kv + "': '" + key + "' is a sweep axis; give its values " +
                          "with the axis option only");
  }
  std::string effective;
  loadCosimConfig(request.config, request.sets, &effective);

  const fs::path dir = fs::absolute(request.out).lexically_normal();
  const fs::path base_ini = dir / "base.ini";
  std::error_code ec;
  if (fs::is_directory(dir, ec) && !fs::exists(base_ini, ec) &&
      fs::directory_iterator(dir, ec) != fs::directory_iterator())
    throw ConfigError("--out " + dir.string() +
                      ": exists and is not a sweep directory (no base.ini); nothing was touched: "
                      "choose a new or empty directory");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw ConfigError("--out " + dir.string() + ": exists and is not a directory");
  if (fs::exists(base_ini, ec) && readText(base_ini) != effective)
    throw ConfigError(base_ini.string() +
                      ": this sweep directory was made with another configuration (--config or "
                      "--set differ); use another --out, or remove the directory");

  // The full grid, the last axis varying fastest.
  std::vector<PlannedJob> planned;
  std::size_t total = 1;
  for (const SweepAxis& a : axes) total *= a.values.size();
  std::set<std::string> ids;
  for (std::size_t job_index = 0; job_index < total; ++job_index) {
    std::vector<std::size_t> at(axes.size(), 0);
    for (std::size_t a = axes.size(), rest = job_index; a-- > 0;) {
      at[a] = rest % axes[a].values.size();
      rest /= axes[a].values.size();
    }
    PlannedJob p;
    std::string id;
    std::vector<std::string> sets = request.sets;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const std::string& v = axes[a].values[at[a]];
      id += (id.empty() ? "" : "_") + axes[a].id_prefix + v;
      p.sets.emplace_back(axes[a].key, v);
      sets.push_back(axes[a].key + "=" + v);
    }
    p.job.id = idSafe(id.empty() ? "base" : id);
    if (!ids.insert(p.job.id).second)
      throw ConfigError("sweep: two jobs would share the id '" + p.job.id +
                        "' (values differing only in characters outside [A-Za-z0-9._-])");
    try {
      loadCosimConfig(request.config, sets);
    } catch (const ConfigError& e) {
      throw ConfigError("job " + p.job.id + ": " + e.what());
    }
    p.job.result_dir = dir / "jobs" / p.job.id;
    p.job.args = {"run", "--config", base_ini.string()};
    for (const auto& [k, v] : p.sets) {
      p.job.args.push_back("--set");
      p.job.args.push_back(k + "=" + v);
    }
    // Only incomplete job folders are run again (JobRunner): they may be replaced.
    p.job.args.push_back("--overwrite");
    p.job.args.push_back("--out");
    p.job.args.push_back(p.job.result_dir.string());
    planned.push_back(std::move(p));
  }

  fs::create_directories(dir / "jobs", ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  // base.ini appears once (no-replace): a second sweep started at the same time into DIR with
  // another configuration is refused instead of replacing the first's.
  if (!fs::exists(base_ini)) {
    const fs::path staged = temporaryPathOf(base_ini);
    writeFileAtomically(staged, effective);
    if (!renameNoReplace(staged, base_ini, ec)) {
      fs::remove(staged, ec);
      if (readText(base_ini) != effective)
        throw ConfigError(base_ini.string() +
                          ": another sweep into this directory started at the same time with "
                          "another configuration; use another --out");
    }
  }
  const std::string list_text = jsonFileText(jobListJson(dir, base_ini, axes, planned));
  writeFileAtomically(dir / "jobs.json", list_text);

  std::vector<Job> jobs;
  for (const PlannedJob& p : planned) jobs.push_back(p.job);
  if (!request.emit_jobs.empty()) {
    const fs::path file = fs::absolute(request.emit_jobs);
    if (!file.parent_path().empty()) fs::create_directories(file.parent_path(), ec);
    writeFileAtomically(file, list_text);
    std::printf(
        "cosim sweep: %zu jobs -> %s (and %s)\n  run one with: cosim run-job %s --index I   (I "
        "= 0..%zu)\n  then: cosim merge %s\n",
        jobs.size(), file.c_str(), (dir / "jobs.json").c_str(), file.c_str(), jobs.size() - 1,
        dir.c_str());
    return 0;
  }

  JobRunnerOptions options;
  options.jobs = request.jobs;
  options.executable = request.executable;
  options.log_dir = dir / "logs";
  if (request.progress) options.progress = &std::cerr;
  options.progress_terminal = ::isatty(STDERR_FILENO) != 0;
  std::printf("cosim sweep: %zu jobs in %s\n", jobs.size(), dir.c_str());
  std::fflush(stdout);
  const std::vector<JobOutcome> outcomes = runJobs(jobs, options);
  bool interrupted = false;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    recordOutcome(dir, jobs[i], outcomes[i]);
    interrupted = interrupted || outcomes[i].interrupted;
  }
  if (interrupted) {
    std::fprintf(stderr,
                 "cosim sweep: interrupted; finished jobs are kept in %s, rerun the same command "
                 "to resume\n",
                 (dir / "jobs").c_str());
    return exitInterrupted();
  }
  const MergeResult merged = mergeSweep(dir);
  return merged.complete() ? 0 : 1;
}

JobList readJobList(const fs::path& file) {
  const ordered_json root = readJsonFile(file);
  if (memberText(root, "format") != kJobListFormat)
    throw std::runtime_error(file.string() + ": not a cosim job list (\"format\": \"" +
                             kJobListFormat + "\" expected)");
  const ordered_json* version = member(root, "version");
  if (!version || !version->is_number() || version->get<double>() != kJobListVersion)
    throw std::runtime_error(file.string() + ": job list version " +
                             (version ? version->dump() : "?") + " (this cosim reads version " +
                             std::to_string(kJobListVersion) + ")");
  JobList list;
  list.dir = memberText(root, "dir");
  const ordered_json* jobs = member(root, "jobs");
  if (!jobs || !jobs->is_array()) throw std::runtime_error(file.string() + ": no \"jobs\" array");
  for (std::size_t i = 0; i < jobs->size(); ++i) {
    const ordered_json& j = (*jobs)[i];
    const std::string where = file.string() + ": jobs[" + std::to_string(i) + "]";
    const ordered_json* args = member(j, "args");
    Job job;
    job.id = memberText(j, "id");
    if (job.id.empty()) throw std::runtime_error(where + ": \"id\" missing");
    if (!args || !args->is_array() || args->empty())
      throw std::runtime_error(where + ": \"args\" missing");
    for (const ordered_json& a : *args) {
      if (!a.is_string()) throw std::runtime_error(where + ": \"args\" must be strings");
      job.args.push_back(a.get<std::string>());
    }
    job.result_dir = memberText(j, "result_dir");
    list.jobs.push_back(std::move(job));
  }
  return list;
}

int runJobFromList(const fs::path& file, int index, const std::string& executable) {
  const JobList list = readJobList(file);
  const int n = static_cast<int>(list.jobs.size());
  if (index < 0 || index >= n)
    throw ConfigError("--index " + std::to_string(index) + ": " + file.string() + " has jobs 0.." +
                      std::to_string(n - 1));
  const Job& job = list.jobs[index];
  JobRunnerOptions options;
  options.jobs = 1;
  options.executable = executable;
  if (!list.dir.empty()) options.log_dir = list.dir / "logs";
  const JobOutcome o = runJobs({job}, options).front();
  recordOutcome(list.dir, job, o);
  if (o.skipped) {
    std::printf("cosim run-job: %s already finished (%s)\n", job.id.c_str(),
                job.result_dir.c_str());
    return 0;
  }
  if (o.ok) {
    std::printf("cosim run-job: %s done in %.1f s -> %s\n", job.id.c_str(), o.seconds,
                job.result_dir.c_str());
    return 0;
  }
  if (isStoppedRun(job, o)) {
    std::printf("cosim run-job: %s stopped early (records kept) -> %s: %s\n", job.id.c_str(),
                job.result_dir.c_str(), o.message.c_str());
    return 0;
  }
  std::fprintf(stderr, "cosim run-job: %s %s (exit %d): %s\n", job.id.c_str(),
               o.interrupted ? "interrupted" : "failed", o.exit_code, o.message.c_str());
  if (!options.log_dir.empty())
    std::fprintf(stderr, "  log: %s\n", (options.log_dir / (job.id + ".err")).c_str());
  return o.interrupted ? exitInterrupted() : (o.exit_code != 0 ? o.exit_code : 1);
}

}  // namespace canyon::cosim
