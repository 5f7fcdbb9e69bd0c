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

std::vector<Row> rows(const ChannelStatisticsMedians& ours,
                      const ChannelStatisticsMedians& authors) {
  return {
      {"paths within 10 dB of the strongest", ours.within_10db, authors.within_10db, 1},
      {"paths within 20 dB of the strongest", ours.within_20db, authors.within_20db, 1},
      {"second strongest path relative (dB)", ours.second_rel_db, authors.second_rel_db, 1},
      {"RMS delay spread (ns)", ours.rms_delay_spread_s * 1e9, authors.rms_delay_spread_s * 1e9, 2},
      {"AoA azimuth spread at the car (deg)", ours.aoa_az_spread_rad * kRadToDeg,
       authors.aoa_az_spread_rad * kRadToDeg, 2},
      {"share of array-snapshots with a LOS path", ours.los_share, authors.los_share, 2},
      {"share of array-snapshots whose strongest path is the LOS", ours.los_strongest_share,
       authors.los_strongest_share, 2},
  };
}

std::string samplesCsv(const TraceComparison& c) {
  std::ostringstream os;
  os << "snapshot,array,source,num_paths,within_10db,within_20db,second_rel_db,"
        "rms_delay_spread_ns,aoa_az_spread_deg,has_los,los_strongest\n";
  for (std::size_t i = 0; i < c.ours_samples.size(); ++i) {
    for (int source = 0; source < 2; ++source) {
      const ChannelStatistics& s = source == 0 ? c.ours_samples[i] : c.authors_samples[i];
      os << c.snapshot_index[i] << "," << c.array_index[i] << ","
         << (source == 0 ? "ours" : "authors") << "," << s.num_paths << "," << s.within_10db << ","
         << s.within_20db << "," << fixed(s.second_rel_db, 3) << ","
         << fixed(s.rms_delay_spread_s * 1e9, 3) << "," << fixed(s.aoa_az_spread_rad * kRadToDeg, 3)
         << "," << (s.has_los ? 1 : 0) << "," << (s.los_strongest ? 1 : 0) << "\n";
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
  channel::ImageMethodTracer tracer(
      channel::loadScene(config.scenario.buildings_file, config.scenario.building_tags), bs,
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
  for (int a = 0; a < radio::kNumEgoArrays; ++a) {
    std::vector<ChannelStatistics> ours_a, authors_a;
    for (std::size_t i = 0; i < c.array_index.size(); ++i) {
      if (c.array_index[i] != a) continue;
      ours_a.push_back(c.ours_samples[i]);
      authors_a.push_back(c.authors_samples[i]);
    }
    // An array with no path in any snapshot keeps its zero medians (no LOS either).
    auto medians = [](const std::vector<ChannelStatistics>& v) {
      for (const ChannelStatistics& s : v)
        if (s.num_paths > 0) return medianStatistics(v);
      ChannelStatisticsMedians none;
      none.second_rel_db = none.within_10db = none.within_20db = std::nan("");
      return none;
    };
    c.ours_by_array[static_cast<std::size_t>(a)] = medians(ours_a);
    c.authors_by_array[static_cast<std::size_t>(a)] = medians(authors_a);
  }
  return c;
}

std::string comparisonMarkdown(const TraceComparison& c) {
  std::ostringstream os;
  os << "| median over array-snapshots (" << c.snapshots << " snapshots x 4 arrays, "
     << kComparedPathsPerArray << " strongest paths) | ours | authors | ours / authors |\n"
     << "| --- | --- | --- | --- |\n";
  for (const Row& r : rows(c.ours, c.authors))
    os << "| " << r.name << " | " << fixed(r.ours, r.digits) << " | " << fixed(r.authors, r.digits)
       << " | " << fixed(r.ours / r.authors, 2) << " |\n";
  // Per array: ours / authors side by side.
  const radio::EgoArrayLayout layout;
  os << "\n| per array, ours / authors (" << c.snapshots << " snapshots each)";
  for (const radio::RoofArray& a : layout.arrays) os << " | " << a.name;
  os << " |\n| ---";
  for (int a = 0; a < radio::kNumEgoArrays; ++a) os << " | ---";
  os << " |\n";
  const std::size_t n = rows(c.ours, c.authors).size();
  for (std::size_t i = 0; i < n; ++i) {
    os << "| " << rows(c.ours, c.authors)[i].name;
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const Row r = rows(c.ours_by_array[static_cast<std::size_t>(a)],
                         c.authors_by_array[static_cast<std::size_t>(a)])[i];
      os << " | " << fixed(r.ours, r.digits) << " / " << fixed(r.authors, r.digits);
    }
    os << " |\n";
  }
  return os.str();
}

std::string comparisonCsv(const TraceComparison& c) {
  std::ostringstream os;
  os << "statistic,ours,authors,ratio,snapshots,samples_ours,samples_authors,array\n";
  auto group = [&](const ChannelStatisticsMedians& ours, const ChannelStatisticsMedians& authors,
                   const std::string& array) {
    for (const Row& r : rows(ours, authors))
      os << '"' << r.name << "\"," << fixed(r.ours, 4) << "," << fixed(r.authors, 4) << ","
         << fixed(r.ours / r.authors, 4) << "," << c.snapshots << "," << ours.samples << ","
         << authors.samples << "," << array << "\n";
  };
  group(c.ours, c.authors, "all");
  const radio::EgoArrayLayout layout;
  for (int a = 0; a < radio::kNumEgoArrays; ++a)
    group(c.ours_by_array[static_cast<std::size_t>(a)],
          c.authors_by_array[static_cast<std::size_t>(a)],
          layout.arrays[static_cast<std::size_t>(a)].name);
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
