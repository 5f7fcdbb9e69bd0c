#include "cosim/commands/TraceCompareCommand.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>

#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/SceneLoader.h"
#include "channel/sources/AuthorsRaytraceSource.h"
#include "cosim/records/RunDirectory.h"

namespace canyon::cosim {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

struct Row {
  const char* name;
  double ours, authors;
  int digits;
};

std::vector<Row> rows(const TraceComparison& c) {
  return {
      {"paths within 10 dB of the strongest", c.ours.within_10db, c.authors.within_10db, 1},
      {"paths within 20 dB of the strongest", c.ours.within_20db, c.authors.within_20db, 1},
      {"second strongest path relative (dB)", c.ours.second_rel_db, c.authors.second_rel_db, 1},
      {"RMS delay spread (ns)", c.ours.rms_delay_spread_s * 1e9, c.authors.rms_delay_spread_s * 1e9,
       2},
      {"AoA azimuth spread at the car (deg)", c.ours.aoa_az_spread_rad * kRadToDeg,
       c.authors.aoa_az_spread_rad * kRadToDeg, 2},
  };
}

std::string samplesCsv(const TraceComparison& c) {
  std::ostringstream os;
  os << "snapshot,array,source,num_paths,within_10db,within_20db,second_rel_db,"
        "rms_delay_spread_ns,aoa_az_spread_deg\n";
  for (std::size_t i = 0; i < c.ours_samples.size(); ++i) {
    for (int source = 0; source < 2; ++source) {
      const ChannelStatistics& s = source == 0 ? c.ours_samples[i] : c.authors_samples[i];
      os << c.snapshot_index[i] << "," << c.array_index[i] << ","
         << (source == 0 ? "ours" : "authors") << "," << s.num_paths << "," << s.within_10db << ","
         << s.within_20db << "," << fixed(s.second_rel_db, 3) << ","
         << fixed(s.rms_delay_spread_s * 1e9, 3) << "," << fixed(s.aoa_az_spread_rad * kRadToDeg, 3)
         << "\n";
    }
  }
  return os.str();
}

}  // namespace

TraceComparison compareWithAuthors(const CosimConfig& config, const TraceCompareRequest& request) {
  if (request.dir.empty()) throw ConfigError("--compare: the export's directory is required");
  if (request.every < 1)
    throw ConfigError("--every " + std::to_string(request.every) + ": allowed >= 1");
  channel::AuthorsRaytraceOptions import_options;
  import_options.export_tx_power_dbm = request.export_tx_power_dbm;
  const channel::AuthorsRaytraceSource authors(request.dir, import_options);

  radio::BsArray bs = config.bs;
  bs.position_world_m = authors.bsPosition();  // as `cosim import`: the export's BS wins
  channel::ImageMethodTracer tracer(channel::loadScene(config.scenario.buildings_file), bs,
                                    config.ego_arrays, config.raytrace);
  TraceComparison c;
  channel::PathSet ours;
  for (int k = 0; k < authors.numSnapshots(); k += request.every) {
    channel::TrafficSnapshot snapshot;
    snapshot.step = k;
    snapshot.ego = authors.egoPose(k);
    tracer.paths(snapshot, &ours);
    const channel::PathSet& theirs = authors.pathsAt(k);
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      c.snapshot_index.push_back(k);
      c.array_index.push_back(a);
      c.ours_samples.push_back(channelStatistics(ours[a]));
      c.authors_samples.push_back(channelStatistics(theirs[a]));
    }
    ++c.snapshots;
  }
  c.ours = medianStatistics(c.ours_samples);
  c.authors = medianStatistics(c.authors_samples);
  return c;
}

std::string comparisonMarkdown(const TraceComparison& c) {
  std::ostringstream os;
  os << "| median over array-snapshots (" << c.snapshots << " snapshots x 4 arrays, "
     << kComparedPathsPerArray << " strongest paths) | ours | authors | ours / authors |\n"
     << "| --- | --- | --- | --- |\n";
  for (const Row& r : rows(c))
    os << "| " << r.name << " | " << fixed(r.ours, r.digits) << " | " << fixed(r.authors, r.digits)
       << " | " << fixed(r.ours / r.authors, 2) << " |\n";
  return os.str();
}

std::string comparisonCsv(const TraceComparison& c) {
  std::ostringstream os;
  os << "statistic,ours,authors,ratio,snapshots,samples_ours,samples_authors\n";
  for (const Row& r : rows(c))
    os << '"' << r.name << "\"," << fixed(r.ours, 4) << "," << fixed(r.authors, 4) << ","
       << fixed(r.ours / r.authors, 4) << "," << c.snapshots << "," << c.ours.samples << ","
       << c.authors.samples << "\n";
  return os.str();
}

void runTraceCompare(const CosimConfig& config, const std::string& effective_ini,
                     const TraceCompareRequest& request) {
  // Refuse an existing result before the work.
  std::optional<RunDirectory> dir;
  if (!request.out_dir.empty()) dir.emplace(request.out_dir, request.overwrite);
  const TraceComparison c = compareWithAuthors(config, request);
  const std::string md = comparisonMarkdown(c);
  std::cout << md << std::flush;
  if (dir) {
    writeFileAtomically(dir->file("config.ini"), effective_ini + "\n# cosim trace --compare " +
                                                     request.dir + " --every " +
                                                     std::to_string(request.every) + "\n");
    writeFileAtomically(dir->file("comparison.md"), md);
    writeFileAtomically(dir->file("comparison.csv"), comparisonCsv(c));
    writeFileAtomically(dir->file("samples.csv"), samplesCsv(c));
    dir->commit();
  }
}

}  // namespace canyon::cosim
