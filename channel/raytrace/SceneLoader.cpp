#include "channel/raytrace/SceneLoader.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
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

}  // namespace

std::vector<Building> parseBuildingsXml(const std::string& xml_text,
                                        const std::string& source_name) {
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
    bool has_height = false;
    // Diffuse-scattering overrides (EffectiveRoughness.h); unset: the material's defaults.
    double er_s = std::nan(""), er_lambda = std::nan("");
    double er_alpha_r = std::nan(""), er_alpha_i = std::nan("");
    for (const tinyxml2::XMLElement* param = poly->FirstChildElement("param"); param != nullptr;
         param = param->NextSiblingElement("param")) {
      const char* key = param->Attribute("key");
      const char* value = param->Attribute("value");
      if (key == nullptr) continue;
      const std::string k = key;
      if (k == "height") {
        if (value == nullptr || !parseDouble(value, &b.height_m) || !(b.height_m > 0.0))
          fail(source_name, where + ": param height='" + std::string(value ? value : "") +
                                "' must be a number of metres > 0");
        has_height = true;
      } else if (k == "material") {
        if (value == nullptr || !parseMaterial(value, &b.material))
          fail(source_name, where + ": unknown material '" + std::string(value ? value : "") +
                                "' (allowed: " + allowedMaterialNames() + ")");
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
    if (!has_height)
      fail(source_name,
           where + ": missing <param key=\"height\" value=\"...\"/> (metres above ground, > 0)");
    out.push_back(std::move(b));
  }
  return out;
}

std::vector<Building> loadBuildings(const std::string& poly_path) {
  std::ifstream in(poly_path, std::ios::binary);
  if (!in) throw std::runtime_error(poly_path + ": cannot open the polygon file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error(poly_path + ": read error");
  return parseBuildingsXml(text.str(), poly_path);
}

Scene loadScene(const std::string& poly_path) {
  Scene scene;
  for (Building& b : loadBuildings(poly_path)) scene.addBuilding(std::move(b));
  return scene;
}

}  // namespace canyon::channel
