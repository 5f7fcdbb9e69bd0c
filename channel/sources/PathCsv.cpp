#include "channel/sources/PathCsv.h"

#include <charconv>
#include <cmath>
#include <string>

#include "channel/radio/Constants.h"

namespace canyon::channel {
namespace {

void appendNumber(std::string* s, double value, std::chars_format format, int precision) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), value, format, precision);
  s->append(buf, ec == std::errc() ? ptr : buf);
}

const char* kindName(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::kBuilding:
      return "building";
    case SurfaceKind::kGround:
      return "ground";
    case SurfaceKind::kVehicle:
      return "vehicle";
    case SurfaceKind::kOther:
      break;
  }
  return "other";
}

// Labels come from user ids: keep the CSV's separators out of them.
std::string sanitize(std::string label) {
  for (char& ch : label) {
    if (ch == ',' || ch == '|' || ch == '@' || ch == '(' || ch == ')' || ch == ';' || ch == '[' ||
        ch == ']' || ch == '\n' || ch == '\r' || ch == '"')
      ch = '_';
  }
  return label;
}

}  // namespace

const char* pathsCsvHeader() {
  return "array,order,delay_s,power_dbm,phase_deg,aod_az_deg,aod_el_deg,aoa_az_deg,aoa_el_deg,"
         "interactions";
}

void writePathsCsv(std::ostream& out, const PathSet& paths, const Scene* scene,
                   double tx_power_dbm) {
  out << pathsCsvHeader() << '\n';
  std::string row;
  for (std::size_t a = 0; a < paths.size(); ++a) {
    for (const Path& p : paths[a]) {
      row.clear();
      row += std::to_string(a);
      row += ',';
      row += std::to_string(p.order);
      row += ',';
      appendNumber(&row, p.delay_s, std::chars_format::scientific, 9);
      row += ',';
      const double power = std::norm(p.gain);
      appendNumber(&row, power > 0.0 ? tx_power_dbm + 10.0 * std::log10(power) : -INFINITY,
                   std::chars_format::fixed, 4);
      for (double v : {radToDeg(std::arg(p.gain)), radToDeg(p.aod_az_rad), radToDeg(p.aod_el_rad),
                       radToDeg(p.aoa_az_rad), radToDeg(p.aoa_el_rad)}) {
        row += ',';
        appendNumber(&row, v, std::chars_format::fixed, 4);
      }
      row += ',';
      for (int i = 0; i < p.order; ++i) {
        const Interaction& inter = p.interactions[static_cast<std::size_t>(i)];
        if (i > 0) row += '|';
        // Reflections as before (files stay readable by older readers); other mechanisms
        // prefixed: "diffuse>building:..." / "diffraction>vehicle:...".
        if (inter.mechanism == InteractionKind::kDiffuse) row += "diffuse>";
        if (inter.mechanism == InteractionKind::kDiffraction) row += "diffraction>";
        row += kindName(inter.kind);
        if (inter.kind != SurfaceKind::kGround && inter.surface_id >= 0) {
          row += ':';
          row += std::to_string(inter.surface_id);
          if (scene != nullptr && inter.surface_id < static_cast<int>(scene->faces().size())) {
            row += '[';
            row += sanitize(scene->faceLabel(inter.surface_id));
            row += ']';
          }
        }
        row += "@(";
        for (int c = 0; c < 3; ++c) {
          if (c > 0) row += ';';
          appendNumber(&row, inter.point_world_m[c], std::chars_format::fixed, 3);
        }
        row += ')';
      }
      out << row << '\n';
    }
  }
}

}  // namespace canyon::channel
