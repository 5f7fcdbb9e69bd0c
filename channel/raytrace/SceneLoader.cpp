#include "channel/raytrace/SceneLoader.h"

#include "channel/raytrace/BuildingTags.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <tinyxml2.h>

namespace canyon::channel {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::runtime_error(source + ": " + what);
}

bool parseDouble(std::string_view text, double* out) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *out);
  return ec == std::errc() && ptr == end && std::isfinite(*out);
}

// "x,y x,y ..." (or x,y,z) -> points; false on anything that is not a number pair.
bool parseShape(std::string_view shape, std::vector<Eigen::Vector2d>* out, std::string* why) {
  out->clear();
  std::size_t pos = 0;
  while (pos < shape.size()) {
    while (pos < shape.size() && std::isspace(static_cast<unsigned char>(shape[pos]))) ++pos;
    if (pos >= shape.size()) break;
    std::size_t end = pos;
    while (end < shape.size() && !std::isspace(static_cast<unsigned char>(shape[end]))) ++end;
    const std::string_view token = shape.substr(pos, end - pos);
    pos = end;
    double xyz[3] = {0.0, 0.0, 0.0};
    int count = 0;
    std::size_t start = 0;
    bool ok = true;
    while (ok) {
      const std::size_t comma = token.find(',', start);
      const std::string_view part = token.substr(
          start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      if (count >= 3 || !parseDouble(part, &xyz[count])) ok = false;
      ++count;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (!ok || count < 2) {
      *why = "shape point '" + std::string(token) +
             "' is not 'x,y' (or 'x,y,z') with numbers; expected shape=\"x,y x,y x,y ...\"";
      return false;
    }
    out->emplace_back(xyz[0], xyz[1]);
  }
  return true;
}

// Even-odd test of a point strictly inside a simple polygon (on the boundary counts as outside).
bool insidePolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& ring) {
  bool inside = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Eigen::Vector2d& a = ring[i];
    const Eigen::Vector2d& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

// polyconvert writes an OSM multipolygon's inner ring (a courtyard) as a polygon of its own
// with the relation's tags: one that lies inside another footprint is such a hole.
bool isCourtyardOf(const Building& inner, const Building& outer) {
  if (&inner == &outer) return false;
  for (const Eigen::Vector2d& v : inner.footprint_world_m)
    if (!insidePolygon(v, outer.footprint_world_m)) return false;
  return true;
}

}  // namespace

std::vector<Building> parseBuildingsXml(const std::string& xml_text, const std::string& source_name,
                                        const BuildingTagOptions& tag_options,
                                        BuildingsReport* report) {
  {
    std::string why;
    if (!tag_options.IsValid(&why)) throw std::invalid_argument(why);
  }
  BuildingsReport local_report;
  if (report == nullptr) report = &local_report;
  *report = BuildingsReport{};
  std::vector<bool> from_multipolygon;
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml_text.c_str(), xml_text.size()) != tinyxml2::XML_SUCCESS) {
    std::ostringstream msg;
    msg << "malformed XML (line " << doc.ErrorLineNum() << "): " << doc.ErrorStr();
    fail(source_name, msg.str());
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr) fail(source_name, "no root element (expected <additional>)");
  std::vector<Building> out;
  std::set<std::string> seen;
  int index = 0;
  for (const tinyxml2::XMLElement* poly = root->FirstChildElement("poly"); poly != nullptr;
       poly = poly->NextSiblingElement("poly"), ++index) {
    const char* id_attr = poly->Attribute("id");
    const std::string id = id_attr ? id_attr : "#" + std::to_string(index);
    const std::string where =
        "polygon '" + id + "' (line " + std::to_string(poly->GetLineNum()) + ")";
    if (id_attr == nullptr) fail(source_name, where + ": missing attribute id");
    if (!seen.insert(id).second) fail(source_name, where + ": duplicate polygon id");
    // Only building footprints: polyconvert types OSM's land use, water, ... otherwise.
    if (const char* type = poly->Attribute("type")) {
      const std::string t = type;
      if (t.rfind("building", 0) != 0) {
        report->skipped.push_back(id + " (type " + t + ")");
        continue;
      }
    }
    Building b;
    b.id = id;
    const char* shape = poly->Attribute("shape");
    if (shape == nullptr) fail(source_name, where + ": missing attribute shape=\"x,y x,y ...\"");
    std::string why;
    std::vector<Eigen::Vector2d> points;
    if (!parseShape(shape, &points, &why)) fail(source_name, where + ": " + why);
    if (!Scene::checkFootprint(points, &b.footprint_world_m, &why))
      fail(source_name, where + ": " + why +
                            " (shape needs >= 3 distinct points of a simple "
                            "polygon)");
    bool has_material = false;
    std::optional<double> height_tag_m, building_height_tag_m, levels_tag;
    std::optional<std::string> osm_material, osm_facade_material;
    bool multipolygon = false;
    // Diffuse-scattering overrides (EffectiveRoughness.h); unset: the material's defaults.
    double er_s = std::nan(""), er_lambda = std::nan("");
    double er_alpha_r = std::nan(""), er_alpha_i = std::nan("");
    for (const tinyxml2::XMLElement* param = poly->FirstChildElement("param"); param != nullptr;
         param = param->NextSiblingElement("param")) {
      const char* key = param->Attribute("key");
      const char* value = param->Attribute("value");
      if (key == nullptr) continue;
      const std::string k = key;
      const std::string text = value ? value : "";
      if (k == "height" || k == "building:height") {
        double h = 0.0;
        if (!parseOsmLength_m(text, &h) || !(h > 0.0))
          fail(source_name, where + ": param " + k + "='" + text +
                                "' must be a length > 0: metres, or a number with m, km, ft "
                                "or mi, or 12'6\"");
        (k == "height" ? height_tag_m : building_height_tag_m) = h;
      } else if (k == "building:levels") {
        double levels = 0.0;
        if (!parseDouble(text, &levels) || !(levels > 0.0) || levels > 500.0)
          fail(source_name, where + ": param building:levels='" + text +
                                "' must be a number of storeys in (0, 500]");
        levels_tag = levels;
      } else if (k == "building:material" || k == "building:facade:material") {
        (k == "building:material" ? osm_material : osm_facade_material) = text;
      } else if (k == "type" && text == "multipolygon") {
        multipolygon = true;
      } else if (k == "material") {
        if (value == nullptr || !parseMaterial(value, &b.material))
          fail(source_name, where + ": unknown material '" + std::string(value ? value : "") +
                                "' (allowed: " + allowedMaterialNames() + ")");
        has_material = true;
      } else if (k == "scattering_s" || k == "scattering_lambda") {
        double v = 0.0;
        if (value == nullptr || !parseDouble(value, &v) || v < 0.0 || v > 1.0)
          fail(source_name, where + ": param " + k + "='" + std::string(value ? value : "") +
                                "' must be a number in [0, 1]");
        (k == "scattering_s" ? er_s : er_lambda) = v;
      } else if (k == "scattering_alpha_r" || k == "scattering_alpha_i") {
        double v = 0.0;
        if (value == nullptr || !parseDouble(value, &v) || v != std::floor(v) || v < 0.0 ||
            v > kMaxLobeExponent)
          fail(source_name, where + ": param " + k + "='" + std::string(value ? value : "") +
                                "' must be an integer in [0, " + std::to_string(kMaxLobeExponent) +
                                "]");
        (k == "scattering_alpha_r" ? er_alpha_r : er_alpha_i) = v;
      }
    }
    if (!std::isnan(er_s) || !std::isnan(er_lambda) || !std::isnan(er_alpha_r) ||
        !std::isnan(er_alpha_i)) {
      ScatteringParameters er = defaultScattering(b.material);
      if (!std::isnan(er_s)) er.s = er_s;
      if (!std::isnan(er_lambda)) er.lambda = er_lambda;
      if (!std::isnan(er_alpha_r)) er.alpha_r = static_cast<int>(er_alpha_r);
      if (!std::isnan(er_alpha_i)) er.alpha_i = static_cast<int>(er_alpha_i);
      b.scattering = er;
    }
    // Height: height, else building:height, else building:levels storeys, else the default.
    if (height_tag_m) {
      b.height_m = *height_tag_m;
    } else if (building_height_tag_m) {
      b.height_m = *building_height_tag_m;
    } else if (levels_tag) {
      b.height_m = *levels_tag * tag_options.level_height_m;
    } else if (tag_options.default_height_m > 0.0) {
      b.height_m = tag_options.default_height_m;
      std::ostringstream msg;
      msg << where << ": no height, building:height or building:levels; "
          << tag_options.default_height_m << " m assumed";
      report->warnings.push_back(msg.str());
    } else {
      fail(source_name, where +
                            ": missing <param key=\"height\" value=\"...\"/> (metres above "
                            "ground, > 0), and no building:height or building:levels to take "
                            "it from");
    }
    // Material: ours (material), else OSM's building:material, else its facade's.
    if (!has_material && (osm_material || osm_facade_material)) {
      const std::string& m = osm_material ? *osm_material : *osm_facade_material;
      const char* tag = osm_material ? "building:material" : "building:facade:material";
      if (!materialFromOsm(m, &b.material)) {
        b.material = MaterialId::kConcrete;
        report->warnings.push_back(where + ": " + tag + "='" + m +
                                   "' has no ITU-R P.2040 class here; concrete assumed");
      }
    }
    out.push_back(std::move(b));
    from_multipolygon.push_back(multipolygon);
  }
  // Courtyards: the outer footprint is extruded solid, so its holes are filled.
  std::vector<bool> courtyard(out.size(), false);
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = 0; j < out.size() && from_multipolygon[i] && !courtyard[i]; ++j)
      if (j != i && isCourtyardOf(out[i], out[j])) {
        courtyard[i] = true;
        report->warnings.push_back("polygon '" + out[i].id + "' lies inside polygon '" + out[j].id +
                                   "': a courtyard of a multipolygon, dropped (the courtyard "
                                   "is filled)");
        report->skipped.push_back(out[i].id + " (courtyard of " + out[j].id + ")");
      }
  std::vector<Building> kept;
  kept.reserve(out.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!courtyard[i]) kept.push_back(std::move(out[i]));
  return kept;
}

std::vector<Building> loadBuildings(const std::string& poly_path,
                                    const BuildingTagOptions& tag_options,
                                    BuildingsReport* report) {
  std::ifstream in(poly_path, std::ios::binary);
  if (!in) throw std::runtime_error(poly_path + ": cannot open the polygon file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error(poly_path + ": read error");
  return parseBuildingsXml(text.str(), poly_path, tag_options, report);
}

Scene loadScene(const std::string& poly_path, const BuildingTagOptions& tag_options,
                BuildingsReport* report) {
  Scene scene;
  for (Building& b : loadBuildings(poly_path, tag_options, report)) scene.addBuilding(std::move(b));
  return scene;
}

}  // namespace canyon::channel
