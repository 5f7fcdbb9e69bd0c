#include "cosim/commands/TraceCommand.h"
#include "cosim/commands/SceneWarnings.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "channel/radio/Constants.h"
#include "channel/raytrace/ImageMethodTracer.h"
#include "channel/raytrace/SceneLoader.h"
#include "channel/sources/PathCsv.h"
#include "cosim/config/ResourcePaths.h"
#include "cosim/records/CsvFields.h"
#include "cosim/records/RunDirectory.h"
#include "cosim/records/TracePlot.h"
#include "cosim/sumo/NetFile.h"

namespace canyon::cosim {
namespace {

double parseNumber(const std::string& text, const std::string& what) {
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v))
    throw ConfigError(what + ": '" + text + "' is not a finite number");
  return v;
}

/// Vehicles of one step from a CSV with a header naming at least id, type, x_m, y_m,
/// heading_deg, length_m, width_m, height_m (and optionally step).
std::vector<channel::VehicleBox> readVehicles(const std::string& file, int step) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open the traffic file");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(file + ":1: empty traffic file");
  const std::vector<std::string> header = splitCsvFields(line);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* k :
       {"id", "type", "x_m", "y_m", "heading_deg", "length_m", "width_m", "height_m"})
    if (!col.count(k))
      throw std::runtime_error(file + ":1: the header has no column '" + std::string(k) + "'");
  if (step >= 0 && !col.count("step"))
    throw std::runtime_error(file + ":1: --step given but the file has no 'step' column");
  std::vector<channel::VehicleBox> out;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> f = splitCsvFields(line);
    if (f.size() != header.size())
      throw std::runtime_error(file + ":" + std::to_string(line_no) + ": expected " +
                               std::to_string(header.size()) + " fields, found " +
                               std::to_string(f.size()));
    const std::string where = file + ":" + std::to_string(line_no);
    if (step >= 0 && parseNumber(f[col["step"]], where + " step") != step) continue;
    channel::VehicleBox v;
    v.id = f[col["id"]];
    v.type = f[col["type"]];
    v.center_world_m = Eigen::Vector2d(parseNumber(f[col["x_m"]], where + " x_m"),
                                       parseNumber(f[col["y_m"]], where + " y_m"));
    v.heading_rad = degToRad(parseNumber(f[col["heading_deg"]], where + " heading_deg"));
    v.length_m = parseNumber(f[col["length_m"]], where + " length_m");
    v.width_m = parseNumber(f[col["width_m"]], where + " width_m");
    v.height_m = parseNumber(f[col["height_m"]], where + " height_m");
    out.push_back(std::move(v));
  }
  if (step >= 0 && out.empty())
    throw std::runtime_error(file + ": no vehicles at step " + std::to_string(step));
  return out;
}

}  // namespace

void parsePose(const std::string& text, TraceRequest* request) {
  const std::vector<std::string> f = splitCsvFields(text);
  if (f.size() != 3) throw ConfigError("--at '" + text + "': expected X,Y,HEADING_DEG");
  request->x_m = parseNumber(f[0], "--at X");
  request->y_m = parseNumber(f[1], "--at Y");
  request->heading_rad = degToRad(parseNumber(f[2], "--at HEADING_DEG"));
}

void runTrace(const CosimConfig& config, const std::string& effective_ini,
              const TraceRequest& request) {
  channel::ImageMethodTracerOptions options = config.raytrace;
  if (request.order >= 0) {
    if (request.order > channel::kMaxReflectionOrder)
      throw ConfigError("--order " + std::to_string(request.order) + ": allowed 0..3");
    options.max_order = request.order;
  }
  if (!request.plot_file.empty() && std::filesystem::exists(request.plot_file) &&
      !request.overwrite)
    throw ConfigError("--plot " + request.plot_file +
                      ": exists; pass --overwrite to replace it, or choose another file");
  const OutputSnapshot plot_before =
      request.plot_file.empty() ? OutputSnapshot{} : OutputSnapshot::of(request.plot_file);
  const std::string scene_file =
      request.scene_file.empty() ? config.scenario.buildings_file : request.scene_file;
  channel::BuildingsReport scene_report;
  channel::Scene scene =
      channel::loadScene(scene_file, config.scenario.building_tags, &scene_report);
  printSceneWarnings(std::cerr, "cosim trace", scene_file, scene_report);
  channel::ImageMethodTracer tracer(scene, config.bs, config.ego_arrays, options);

  channel::TrafficSnapshot snapshot;
  snapshot.ego.center_world_m = Eigen::Vector2d(request.x_m, request.y_m);
  snapshot.ego.heading_rad = request.heading_rad;
  if (!request.traffic_file.empty())
    snapshot.others = readVehicles(request.traffic_file, request.traffic_step);
  channel::PathSet paths;
  tracer.paths(snapshot, &paths);

  std::ostringstream csv;
  channel::writePathsCsv(csv, paths, &tracer.scene());
  std::cout << csv.str();

  std::optional<RunDirectory> dir;
  if (!request.out_dir.empty()) {
    dir.emplace(request.out_dir, request.overwrite);
    writeFileAtomically(dir->file("config.ini"), effective_ini);
    writeFileAtomically(dir->file("paths.csv"), csv.str());
  }
  if (!request.plot_file.empty()) {
    TracePlotInput input;
    input.scene = &tracer.scene();
    input.snapshot = &snapshot;
    input.paths = &paths;
    input.bs = config.bs;
    input.layout = config.ego_arrays;
    input.ego_length_m = config.ego.length_m;
    input.ego_width_m = config.ego.width_m;
    if (!config.scenario.net_file.empty())
      input.lanes = readNetLaneShapes(config.scenario.net_file);
    std::ostringstream title;
    title << "ego at (" << request.x_m << ", " << request.y_m << ") m, heading "
          << radToDeg(request.heading_rad) << " deg, order <= " << options.max_order
          << (options.diffuse ? ", diffuse" : "") << (options.diffraction ? ", diffraction" : "");
    input.title = title.str();
    TracePlotOptions plot_options;
    plot_options.script_path = scriptPath("plot_trace.py").string();
    plot_options.python = pythonInterpreter();
    plot_options.before = plot_before;
    plot_options.overwrite = request.overwrite;
    std::string error;
    if (!writeTracePlot(input, request.plot_file, plot_options, &error))
      throw std::runtime_error("--plot " + request.plot_file + ": " + error);
  }
  if (dir) dir->commit();
}

}  // namespace canyon::cosim
