// `cosim merge DIR` (also run by sweep and report): every job's summary.json and configuration
// into DIR/sweep.csv and DIR/sweep.json, with the status of each job.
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
#include "cosim/records/CsvFields.h"
#include "cosim/records/OrderedJsonFile.h"
#include "cosim/records/RunDirectory.h"

namespace canyon::cosim {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

/// Every key of a configuration file cosim wrote (base.ini, a job's config.ini), read through
/// the schema (Boost's .ini parser), with the values as written; empty when it does not load.
std::map<std::string, std::string> configValues(const fs::path& p) {
  try {
    CosimConfig config;
    ConfigSchema schema = makeConfigSchema(&config);
    schema.load(p.string(), {});
    return schema.values();
  } catch (const std::exception&) {
    return {};
  }
}

double egoMeanSpeedKmh(const fs::path& ego_csv) {
  std::ifstream in(ego_csv);
  std::string line;
  if (!std::getline(in, line)) return NAN;
  const int column = csvColumn(splitCsvFields(line), "speed_mps");
  if (column < 0) return NAN;
  double sum = 0;
  long n = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = splitCsvFields(line);
    if (column >= static_cast<int>(fields.size())) continue;
    sum += std::strtod(fields[static_cast<std::size_t>(column)].c_str(), nullptr);
    ++n;
  }
  // Rounded: the CSV should not show the float noise of a constant speed.
  return n ? std::round(sum / n * 3.6 * 1e4) / 1e4 : NAN;
}

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out.push_back('"');
    out.push_back(c == '\n' ? ' ' : c);
  }
  return out + "\"";
}

/// A config value as JSON: an integer or a number when it reads as one, else the text.
ordered_json configValue(const std::string& text) {
  const char* end = text.data() + text.size();
  long long i = 0;
  // Integers first: "60" stays 60, not the 60.0 of a double.
  if (const auto r = std::from_chars(text.data(), end, i);
      !text.empty() && r.ec == std::errc() && r.ptr == end)
    return i;
  double d = 0;
  if (const auto r = std::from_chars(text.data(), end, d);
      !text.empty() && r.ec == std::errc() && r.ptr == end)
    return d;
  return text;
}

/// The value at a dotted path of object keys ("position_error_m.wls.p50"); nullptr when absent.
const ordered_json* atPath(const ordered_json& j, const std::string& dotted) {
  const ordered_json* v = &j;
  std::size_t start = 0;
  while (v) {
    const std::size_t dot = dotted.find('.', start);
    v = member(*v, dotted.substr(start, dot - start));  // the rest when there is no dot
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return v;
}

/// A number of a summary as a sweep.csv cell; "" when absent, null or not a number.
std::string numberCell(const ordered_json* v) {
  return v && v->is_number() ? formatNumber(v->get<double>()) : "";
}

/// A text of a summary as a sweep.csv cell (quoted when needed); "" when absent or not text.
std::string textCell(const ordered_json* v) {
  return v && v->is_string() ? csvCell(v->get<std::string>()) : "";
}

/// The code that made each job (summary.json "provenance"): a sweep whose jobs were run by
/// different builds shows it row by row.
const std::vector<std::string>& provenanceColumns() {
  static const std::vector<std::string> columns = {
      "provenance.git_describe", "provenance.source_dirty", "provenance.build_type",
      "provenance.instruction_set"};
  return columns;
}

}  // namespace

MergeResult mergeSweep(const fs::path& dir_in, bool quiet) {
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  std::error_code ec;
  struct Entry {
    std::string id;
    fs::path result_dir;
    std::map<std::string, std::string> sets;
  };
  std::vector<Entry> entries;
  std::vector<std::string> axis_keys;
  const fs::path list_file = dir / "jobs.json";
  if (fs::exists(list_file, ec)) {
    const ordered_json root = readJsonFile(list_file);
    readJobList(list_file);  // validates the format
    if (const ordered_json* axes = member(root, "axes"); axes && axes->is_array())
      for (const ordered_json& a : *axes)
        if (member(a, "key")) axis_keys.push_back(memberText(a, "key"));
    for (const ordered_json& j : root.at("jobs")) {
      Entry e;
      e.id = memberText(j, "id");
      e.result_dir = memberText(j, "result_dir");
      if (e.result_dir.empty()) e.result_dir = dir / "jobs" / e.id;
      if (const ordered_json* s = member(j, "set"); s && s->is_object())
        for (const auto& [k, v] : s->items()) e.sets[k] = v.is_string() ? v.get<std::string>() : "";
      entries.push_back(std::move(e));
    }
  } else if (fs::is_directory(dir / "jobs", ec)) {
    for (const auto& d : fs::directory_iterator(dir / "jobs", ec)) {
      const std::string name = d.path().filename().string();
      if (name.empty() || name[0] == '.' || !d.is_directory()) continue;
      entries.push_back({name, d.path(), {}});
    }
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& b) { return a.id < b.id; });
  } else {
    throw std::runtime_error(dir.string() + ": not a sweep directory (no jobs.json, no jobs/)");
  }
  const std::map<std::string, std::string> base = configValues(dir / "base.ini");

  // Axis columns: the standard five, then any other swept key.
  std::vector<std::string> config_columns = standardAxisKeys();
  for (const std::string& k : axis_keys)
    if (std::find(config_columns.begin(), config_columns.end(), k) == config_columns.end())
      config_columns.push_back(k);

  struct Row {
    std::string status, message;
    std::map<std::string, std::string> config;
    ordered_json summary;
    double speed_kmh = NAN;
  };
  MergeResult result;
  std::vector<Row> rows;
  std::vector<std::string> estimators, orientation_estimators;
  auto addEstimators = [](const ordered_json* section, std::vector<std::string>* out) {
    if (!section || !section->is_object()) return;
    for (const auto& [name, v] : section->items())
      if (std::find(out->begin(), out->end(), name) == out->end()) out->push_back(name);
  };
  for (const Entry& e : entries) {
    Row row;
    const fs::path summary_file = e.result_dir / "summary.json";
    std::map<std::string, std::string> cfg = base;
    for (const auto& [k, v] : e.sets) cfg[k] = v;
    if (fs::exists(e.result_dir / "config.ini", ec)) {
      std::map<std::string, std::string> job = configValues(e.result_dir / "config.ini");
      if (!job.empty()) cfg = std::move(job);
    }
    for (const std::string& k : config_columns) row.config[k] = cfg.count(k) ? cfg[k] : "";
    if (fs::exists(e.result_dir, ec) && !isCompleteRunDirectory(e.result_dir)) {
      row.status = "missing";
      row.message = "incomplete (files missing or cut short): rerun the sweep to run it again";
    } else if (fs::exists(summary_file, ec)) {
      try {
        row.summary = readJsonFile(summary_file);
      } catch (const std::exception& ex) {
        row.status = "failed";
        row.message = ex.what();
      }
      if (row.status.empty()) {
        const std::string how =
            member(row.summary, "end") ? memberText(row.summary, "end") : "completed";
        row.status = (how == "completed" || how == "ego_reached_road_end") ? "done" : "stopped";
        row.message = memberText(row.summary, "end_message");
        row.speed_kmh = egoMeanSpeedKmh(e.result_dir / "ego.csv");
        addEstimators(member(row.summary, "position_error_m"), &estimators);
        addEstimators(member(row.summary, "orientation_error_deg"), &orientation_estimators);
      }
    } else if (fs::exists(failureRecord(dir, e.id), ec)) {
      row.status = "failed";
      try {
        const ordered_json r = readJsonFile(failureRecord(dir, e.id));
        const ordered_json* code = member(r, "exit_code");
        row.message = "exit " + (code ? code->dump() : "?") + ": " + memberText(r, "message");
      } catch (const std::exception& ex) {
        row.message = ex.what();
      }
    } else {
      row.status = "missing";
      row.message = "not run yet (or killed)";
    }
    ++result.jobs;
    if (row.status == "done") ++result.done;
    if (row.status == "stopped") ++result.stopped;
    if (row.status == "failed") ++result.failed;
    if (row.status == "missing") ++result.missing;
    rows.push_back(std::move(row));
  }
  // Estimators in the paper's order first, then any others as they appeared.
  auto ordered = [](std::vector<std::string> names, std::vector<std::string> preferred) {
    std::vector<std::string> out;
    for (const std::string& p : preferred)
      if (std::find(names.begin(), names.end(), p) != names.end()) out.push_back(p);
    for (const std::string& n : names)
      if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
    return out;
  };
  estimators = ordered(estimators, {"wls", "ekf", "ukf", "fused", "vpchat"});
  orientation_estimators = ordered(orientation_estimators, {"vochat", "fused", "ekf"});

  std::vector<std::string> metric_columns;
  // Each estimator's percentiles, then the share of steps it gave an output.
  for (const std::string& e : estimators) {
    for (const char* p : {"p50", "p80", "p95", "mean"})
      metric_columns.push_back("position_error_m." + e + "." + p);
    metric_columns.push_back("availability." + e);
  }
  for (const std::string& e : orientation_estimators) {
    for (const char* p : {"p50", "p80", "p95", "mean"})
      metric_columns.push_back("orientation_error_deg." + e + "." + p);
    metric_columns.push_back("availability." + e);
  }
  // The Cramer-Rao bounds of the pose (metrics.crlb; docs/crlb.md) and the estimators'
  // efficiency against them, when the jobs computed them.
  for (const char* b : {"position_m", "heading_deg", "clock_ns", "position_known_heading_m"})
    for (const char* p : {"p50", "p80", "p95", "mean"})
      metric_columns.push_back(std::string("crlb.") + b + "." + p);
  for (const std::string& e : estimators) metric_columns.push_back("efficiency." + e + ".position");
  for (const std::string& e : orientation_estimators)
    if (e != "road_direction")  // a map fact, not an estimator (CrlbMetrics)
      metric_columns.push_back("efficiency." + e + ".heading");
  for (const char* c :
       {"channel.los_blocked_fraction.all_arrays", "channel.strongest_path_snr_db.median",
        "channel_error.delay_ns.p50", "channel_error.delay_ns.p95", "channel_error.aoa_az_deg.p50",
        "channel_error.aoa_az_deg.p95", "channel_error.aod_az_deg.p50",
        "channel_error.aod_az_deg.p95", "track.no_fix_steps", "track.losses",
        "track.losses_per_100_steps", "track.reacquisitions", "ego_lateral_offset_abs_m.p95",
        "ego_heading_deviation_abs_deg.p95", "timing_ms_per_step.total"})
    metric_columns.push_back(c);

  std::ostringstream csv;
  csv << "job_id,status";
  for (const std::string& c : config_columns) csv << ',' << c;
  csv << ",end,steps,ego_speed_mean_kmh";
  for (const std::string& c : metric_columns) csv << ',' << c;
  for (const std::string& c : provenanceColumns()) csv << ',' << c;
  csv << ",message\n";

  ordered_json sweep;
  sweep["format"] = "cosim-sweep";
  sweep["version"] = 1;
  sweep["dir"] = dir.string();
  sweep["axes"] = axis_keys;
  sweep["counts"] = {{"jobs", result.jobs},
                     {"done", result.done},
                     {"stopped", result.stopped},
                     {"failed", result.failed},
                     {"missing", result.missing}};
  ordered_json jobs_json = ordered_json::array();

  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    csv << csvCell(entries[i].id) << ',' << r.status;
    for (const std::string& c : config_columns) csv << ',' << csvCell(r.config.at(c));
    csv << ',' << memberText(r.summary, "end") << ',' << numberCell(member(r.summary, "steps"))
        << ',' << (std::isfinite(r.speed_kmh) ? formatNumber(r.speed_kmh) : "");
    for (const std::string& c : metric_columns) csv << ',' << numberCell(atPath(r.summary, c));
    for (const std::string& c : provenanceColumns()) csv << ',' << textCell(atPath(r.summary, c));
    csv << ',' << csvCell(r.message) << '\n';

    ordered_json j;
    j["id"] = entries[i].id;
    j["status"] = r.status;
    j["result_dir"] = entries[i].result_dir.string();
    ordered_json config = ordered_json::object();
    for (const std::string& c : config_columns) config[c] = configValue(r.config.at(c));
    j["config"] = std::move(config);
    if (!r.message.empty()) j["message"] = r.message;
    if (std::isfinite(r.speed_kmh)) j["ego_speed_mean_kmh"] = r.speed_kmh;
    if (!r.summary.is_null()) j["summary"] = r.summary;
    jobs_json.push_back(std::move(j));
  }
  sweep["jobs"] = std::move(jobs_json);
  writeFileAtomically(dir / "sweep.csv", csv.str());
  writeFileAtomically(dir / "sweep.json", jsonFileText(sweep));

  if (!quiet) {
    std::printf("cosim merge: %d jobs: %d done, %d stopped early, %d failed, %d missing -> %s\n",
                result.jobs, result.done, result.stopped, result.failed, result.missing,
                (dir / "sweep.csv").c_str());
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (rows[i].status != "done")
        std::printf("  %-8s %s: %s\n", rows[i].status.c_str(), entries[i].id.c_str(),
                    rows[i].message.c_str());
  }
  return result;
}

}  // namespace canyon::cosim
