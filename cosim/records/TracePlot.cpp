#include "cosim/records/TracePlot.h"

#include <cassert>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "channel/radio/Constants.h"
#include "channel/sources/PathCsv.h"
#include "cosim/jobs/Subprocess.h"

namespace canyon::cosim {
using namespace canyon::channel;  // the scene, vehicles and paths being drawn
namespace {

namespace fs = std::filesystem;

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned char>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string readTail(const fs::path& path, std::size_t max_chars) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  return s;
}

// Runs a shell command with its output in `log`; true if it exited with 0.
/// Runs `argv` with its stdout and stderr into `log`; true when it exits 0.
bool run(const std::vector<std::string>& argv, const fs::path& log) {
  try {
    return runProcess(ProcessSpec::logged(argv, log)) == 0;
  } catch (const std::runtime_error& e) {
    std::ofstream(log) << e.what() << "\n";
    return false;
  }
}

bool writeSideFiles(const TracePlotInput& in, const fs::path& dir, std::string* error) {
  {
    std::ofstream f(dir / "buildings.poly.xml");
    f << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<additional>\n";
    for (const Building& b : in.scene->buildings()) {
      f << "    <poly id=\"" << xmlEscape(b.id) << "\" shape=\"";
      for (std::size_t i = 0; i < b.footprint_world_m.size(); ++i)
        f << (i ? " " : "") << b.footprint_world_m[i].x() << ',' << b.footprint_world_m[i].y();
      f << "\">\n        <param key=\"height\" value=\"" << b.height_m << "\"/>\n"
        << "        <param key=\"material\" value=\"" << materialName(b.material) << "\"/>\n"
        << "    </poly>\n";
    }
    f << "</additional>\n";
    if (!f) return (*error = "cannot write " + (dir / "buildings.poly.xml").string(), false);
  }
  {
    std::ofstream f(dir / "vehicles.csv");
    f << "id,type,x,y,heading_deg,length,width,height\n";
    for (const channel::VehicleBox& v : in.snapshot->others) {
      std::string id = v.id, type = v.type;
      for (std::string* s : {&id, &type})
        for (char& c : *s)
          if (c == ',' || c == '\n') c = '_';
      f << id << ',' << type << ',' << v.center_world_m.x() << ',' << v.center_world_m.y() << ','
        << radToDeg(v.heading_rad) << ',' << v.length_m << ',' << v.width_m << ',' << v.height_m
        << '\n';
    }
    if (!f) return (*error = "cannot write " + (dir / "vehicles.csv").string(), false);
  }
  {
    std::ofstream f(dir / "paths.csv");
    channel::writePathsCsv(f, *in.paths, in.scene, in.tx_power_dbm);
    if (!f) return (*error = "cannot write " + (dir / "paths.csv").string(), false);
  }
  {
    std::ofstream f(dir / "meta.json");
    f.precision(10);
    const Eigen::Vector3d& bs = in.bs.position_world_m;
    const EgoPose& ego = in.snapshot->ego;
    f << "{\n  \"title\": " << jsonString(in.title) << ",\n  \"bs\": {\"x\": " << bs.x()
      << ", \"y\": " << bs.y() << ", \"z\": " << bs.z()
      << ", \"boresight_deg\": " << radToDeg(in.bs.boresight_az_world_rad) << "},\n"
      << "  \"ego\": {\"x\": " << ego.center_world_m.x() << ", \"y\": " << ego.center_world_m.y()
      << ", \"heading_deg\": " << radToDeg(ego.heading_rad) << ", \"length\": " << in.ego_length_m
      << ", \"width\": " << in.ego_width_m << "},\n  \"arrays\": [";
    for (int a = 0; a < radio::kNumEgoArrays; ++a) {
      const Eigen::Vector3d p = in.layout.worldPosition(a, ego.center_world_m, ego.heading_rad);
      f << (a ? ",\n    " : "\n    ")
        << "{\"name\": " << jsonString(in.layout.arrays[static_cast<std::size_t>(a)].name)
        << ", \"x\": " << p.x() << ", \"y\": " << p.y() << ", \"z\": " << p.z()
        << ", \"boresight_deg\": " << radToDeg(in.layout.worldBoresightAz(a, ego.heading_rad))
        << "}";
    }
    f << "\n  ],\n  \"lanes\": [";
    for (std::size_t i = 0; i < in.lanes.size(); ++i) {
      const NetLaneShape& lane = in.lanes[i];
      f << (i ? ",\n    " : "\n    ") << "{\"id\": " << jsonString(lane.id)
        << ", \"width\": " << lane.width_m
        << ", \"internal\": " << (lane.internal ? "true" : "false") << ", \"points\": [";
      for (std::size_t k = 0; k < lane.shape_m.size(); ++k)
        f << (k ? ", " : "") << "[" << lane.shape_m[k].x() << ", " << lane.shape_m[k].y() << "]";
      f << "]}";
    }
    f << "\n  ]\n}\n";
    if (!f) return (*error = "cannot write " + (dir / "meta.json").string(), false);
  }
  return true;
}

}  // namespace

bool writeTracePlot(const TracePlotInput& input, const std::string& png_path,
                    const TracePlotOptions& options, std::string* error) {
  assert(input.scene && input.snapshot && input.paths && error);
  std::error_code ec;
  if (options.script_path.empty() || !fs::is_regular_file(options.script_path, ec))
    return (*error = "trace plot: script not found: '" + options.script_path + "'", false);
  if (!fs::exists(options.python, ec))
    return (*error = "trace plot: python3 not found at '" + options.python +
                     "' (install python3 and python3-matplotlib)",
            false);

  std::string tmpl = (fs::temp_directory_path(ec) / "canyon_trace_XXXXXX").string();
  if (ec || ::mkdtemp(tmpl.data()) == nullptr)
    return (*error = "trace plot: cannot create a temporary directory", false);
  const fs::path dir = tmpl;
  struct Cleanup {
    fs::path dir;
    bool keep;
    ~Cleanup() {
      std::error_code ignored;
      if (!keep) fs::remove_all(dir, ignored);
    }
  } cleanup{dir, options.keep_temp_dir};

  const fs::path log = dir / "python.log";
  if (!run({options.python, "-c", "import matplotlib"}, log))
    return (*error = "trace plot: matplotlib is not importable by " + options.python +
                     " (install python3-matplotlib): " + readTail(log, 400),
            false);
  if (!writeSideFiles(input, dir, error)) return false;

  const fs::path tmp_png = dir / "plot.png";
  const std::vector<std::string> command = {options.python, options.script_path,
                                            "--buildings",  (dir / "buildings.poly.xml").string(),
                                            "--vehicles",   (dir / "vehicles.csv").string(),
                                            "--paths",      (dir / "paths.csv").string(),
                                            "--meta",       (dir / "meta.json").string(),
                                            "--out",        tmp_png.string()};
  if (!run(command, log) || !fs::is_regular_file(tmp_png, ec))
    return (*error = "trace plot: " + options.script_path + " failed: " + readTail(log, 2000),
            false);

  // Into place atomically: copy next to the target, then a no-replace commit.
  const fs::path target = fs::absolute(png_path).lexically_normal();
  const fs::path staging = stagingPathOf(target);
  fs::copy_file(tmp_png, staging, fs::copy_options::overwrite_existing, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(staging, ignored);
    return (*error = "trace plot: cannot write '" + png_path + "': " + ec.message(), false);
  }
  try {
    commitOutput(staging, target, options.before, options.overwrite);
  } catch (const OutputConflict&) {
    throw;
  } catch (const std::exception& e) {
    std::error_code ignored;
    fs::remove(staging, ignored);
    return (*error = std::string("trace plot: ") + e.what(), false);
  }
  return true;
}

}  // namespace canyon::cosim
