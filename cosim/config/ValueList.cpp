#include "cosim/config/ValueList.h"

#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include "cosim/config/ConfigSchema.h"

namespace canyon::cosim {

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const std::size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

std::string formatNumber(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::vector<std::string> parseValues(const std::string& flag, const std::string& text,
                                     ValueKind kind) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  std::set<std::string> seen;
  while (std::getline(ss, item, ',')) {
    const std::string v = trim(item);
    const std::string where = flag + " '" + text + "': ";
    if (v.empty()) throw ConfigError(where + "empty value (expected V1,V2,...)");
    std::string canonical = v;
    const char* end = v.data() + v.size();
    if (kind == ValueKind::kReal) {
      double d = 0;
      const auto r = std::from_chars(v.data(), end, d);
      if (r.ec != std::errc() || r.ptr != end || !std::isfinite(d))
        throw ConfigError(where + "'" + v + "' is not a number");
      canonical = formatNumber(d);
    } else if (kind == ValueKind::kInt) {
      long long i = 0;
      const auto r = std::from_chars(v.data(), end, i);
      if (r.ec != std::errc() || r.ptr != end)
        throw ConfigError(where + "'" + v + "' is not an integer");
      canonical = std::to_string(i);
    } else if (kind == ValueKind::kUint) {
      unsigned long long u = 0;
      const auto r = std::from_chars(v.data(), end, u);
      if (r.ec != std::errc() || r.ptr != end)
        throw ConfigError(where + "'" + v + "' is not a non-negative integer");
      canonical = std::to_string(u);
    }
    if (!seen.insert(canonical).second) throw ConfigError(where + "'" + v + "' appears twice");
    out.push_back(canonical);
  }
  if (out.empty()) throw ConfigError(flag + ": expected V1,V2,...");
  return out;
}

}  // namespace canyon::cosim
