#include "channel/raytrace/BuildingTags.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <utility>

namespace canyon::channel {
namespace {

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// A leading decimal number of `s`; the rest of `s` stays in `s`.
bool leadingNumber(std::string_view* s, double* out) {
  const char* end = s->data() + s->size();
  const auto [ptr, ec] = std::from_chars(s->data(), end, *out);
  if (ec != std::errc() || ptr == s->data()) return false;
  s->remove_prefix(static_cast<std::size_t>(ptr - s->data()));
  return true;
}

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

bool BuildingTagOptions::IsValid(std::string* why) const {
  auto bad = [why](const std::string& message) {
    if (why) *why = "BuildingTagOptions." + message;
    return false;
  };
  if (!(std::isfinite(level_height_m) && level_height_m > 0.0 && level_height_m <= 10.0)) {
    std::ostringstream msg;
    msg << "level_height_m = " << level_height_m << " must be in (0, 10] m";
    return bad(msg.str());
  }
  if (!(std::isfinite(default_height_m) && default_height_m >= 0.0 && default_height_m <= 1000.0)) {
    std::ostringstream msg;
    msg << "default_height_m = " << default_height_m << " must be in [0, 1000] m (0: none)";
    return bad(msg.str());
  }
  return true;
}

bool parseOsmLength_m(std::string_view text, double* out_m) {
  std::string_view s = trimmed(text);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double value = 0.0;
  if (!leadingNumber(&s, &value)) return false;
  s = trimmed(s);
  double metres = 0.0;
  if (s.empty() || s == "m") {
    metres = value;
  } else if (s == "km") {
    metres = value * 1000.0;
  } else if (s == "ft") {
    metres = value * 0.3048;
  } else if (s == "mi") {
    metres = value * 1609.344;
  } else if (s.front() == '\'') {  // feet and inches: 12'6"
    s.remove_prefix(1);
    s = trimmed(s);
    double inches = 0.0;
    if (!s.empty()) {
      if (!leadingNumber(&s, &inches) || trimmed(s) != "\"") return false;
    }
    metres = value * 0.3048 + inches * 0.0254;
  } else {
    return false;
  }
  if (!std::isfinite(metres)) return false;
  *out_m = metres;
  return true;
}

bool materialFromOsm(std::string_view osm_value, MaterialId* out) {
  static const std::pair<const char*, MaterialId> kTable[] = {
      {"glass", MaterialId::kGlass},           {"mirror", MaterialId::kGlass},
      {"concrete", MaterialId::kConcrete},     {"reinforced_concrete", MaterialId::kConcrete},
      {"cement_block", MaterialId::kConcrete}, {"plaster", MaterialId::kConcrete},
      {"brick", MaterialId::kBrick},           {"stone", MaterialId::kBrick},
      {"sandstone", MaterialId::kBrick},       {"limestone", MaterialId::kBrick},
      {"masonry", MaterialId::kBrick},         {"metal", MaterialId::kMetal},
      {"metal_plates", MaterialId::kMetal},    {"steel", MaterialId::kMetal},
      {"aluminium", MaterialId::kMetal},       {"wood", MaterialId::kWood},
      {"timber_framing", MaterialId::kWood},   {"plasterboard", MaterialId::kPlasterboard},
  };
  const std::string v = lowercase(trimmed(osm_value));
  for (const auto& [name, id] : kTable) {
    if (v == name) {
      *out = id;
      return true;
    }
  }
  return false;
}

}  // namespace canyon::channel
