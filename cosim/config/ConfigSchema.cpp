#include "cosim/config/ConfigSchema.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>

#include <boost/program_options.hpp>

namespace po = boost::program_options;

namespace canyon::cosim {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string formatDouble(double v) {
  // Shortest text that reads back to the same double.
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string rangeText(ConfigSchema::Range r) {
  std::ostringstream os;
  os << "[" << (std::isinf(r.min) ? std::string("-inf") : formatDouble(r.min)) << ", "
     << (std::isinf(r.max) ? std::string("inf") : formatDouble(r.max)) << "]";
  return os.str();
}

[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& value,
                       const std::string& what) {
  throw ConfigError(origin + ": key '" + key + "' = '" + value + "': " + what);
}

double parseDouble(const std::string& key, const std::string& value, const std::string& origin) {
  const std::string v = trim(value);
  double out = 0.0;
  const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  if (v.empty() || ec != std::errc() || ptr != v.data() + v.size())
    fail(origin, key, value, "not a number");
  if (std::isnan(out)) fail(origin, key, value, "not a number");
  return out;
}

long long parseInteger(const std::string& key, const std::string& value,
                       const std::string& origin) {
  const std::string v = trim(value);
  long long out = 0;
  const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
  if (v.empty() || ec != std::errc() || ptr != v.data() + v.size())
    fail(origin, key, value, "not an integer");
  return out;
}

}  // namespace

void ConfigSchema::add(Entry entry) {
  if (hasKey(entry.key)) throw std::logic_error("config key registered twice: " + entry.key);
  entries_.push_back(std::move(entry));
}

bool ConfigSchema::hasKey(const std::string& key) const {
  return std::any_of(entries_.begin(), entries_.end(),
                     [&](const Entry& e) { return e.key == key; });
}

void ConfigSchema::addDouble(const std::string& key, double* field, const std::string& doc,
                             Range range) {
  const bool bounded = !std::isinf(range.min) || !std::isinf(range.max);
  add({key, doc, bounded ? "a number in " + rangeText(range) : std::string("a number"),
       [=](const std::string& value, const std::string& origin) {
         const double v = parseDouble(key, value, origin);
         // Infinity only where the range is open on that side ("-inf" = off, for thresholds).
         if (std::isinf(v) && v != range.min && v != range.max)
           fail(origin, key, value, "must be a finite number in " + rangeText(range));
         if (v < range.min || v > range.max)
           fail(origin, key, value, "out of range, allowed " + rangeText(range));
         *field = v;
       },
       [=] { return formatDouble(*field); }});
}

void ConfigSchema::addInt(const std::string& key, int* field, const std::string& doc, Range range) {
  add({key, doc, "an integer in " + rangeText(range),
       [=](const std::string& value, const std::string& origin) {
         const long long v = parseInteger(key, value, origin);
         if (static_cast<double>(v) < range.min || static_cast<double>(v) > range.max)
           fail(origin, key, value, "out of range, allowed integers in " + rangeText(range));
         *field = static_cast<int>(v);
       },
       [=] { return std::to_string(*field); }});
}

void ConfigSchema::addUint64(const std::string& key, std::uint64_t* field, const std::string& doc) {
  add({key, doc, "a non-negative integer",
       [=](const std::string& value, const std::string& origin) {
         const std::string v = trim(value);
         std::uint64_t out = 0;
         const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
         if (v.empty() || ec != std::errc() || ptr != v.data() + v.size())
           fail(origin, key, value, "not a non-negative integer");
         *field = out;
       },
       [=] { return std::to_string(*field); }});
}

void ConfigSchema::addIntList(const std::string& key, std::vector<int>* field,
                              const std::string& doc, Range range) {
  add({key, doc, "comma-separated integers in " + rangeText(range),
       [=](const std::string& value, const std::string& origin) {
         std::vector<int> out;
         std::stringstream ss(value);
         for (std::string item; std::getline(ss, item, ',');) {
           const long long v = parseInteger(key, item, origin);
           if (static_cast<double>(v) < range.min || static_cast<double>(v) > range.max)
             fail(origin, key, value, "element out of range, allowed " + rangeText(range));
           out.push_back(static_cast<int>(v));
         }
         if (out.empty()) fail(origin, key, value, "expected at least one integer");
         *field = std::move(out);
       },
       [=] {
         std::string s;
         for (int v : *field) s += (s.empty() ? "" : ",") + std::to_string(v);
         return s;
       }});
}

void ConfigSchema::addStringList(const std::string& key, std::vector<std::string>* field,
                                 const std::string& doc) {
  add({key, doc, "comma-separated names, or empty for none",
       [=](const std::string& value, const std::string& origin) {
         std::vector<std::string> out;
         if (!trim(value).empty()) {
           std::stringstream ss(value);
           for (std::string item; std::getline(ss, item, ',');) {
             if (trim(item).empty()) fail(origin, key, value, "an empty name in the list");
             out.push_back(trim(item));
           }
         }
         *field = std::move(out);
       },
       [=] {
         std::string s;
         for (const std::string& v : *field) s += (s.empty() ? "" : ",") + v;
         return s;
       }});
}

void ConfigSchema::addOptionalDouble(const std::string& key, std::optional<double>* field,
                                     const std::string& doc, Range range) {
  const bool bounded = !std::isinf(range.min) || !std::isinf(range.max);
  add({key, doc,
       (bounded ? "a number in " + rangeText(range) : std::string("a number")) +
           ", or empty for none",
       [=](const std::string& value, const std::string& origin) {
         if (trim(value).empty()) {
           field->reset();
           return;
         }
         // Infinite values are left to the key's own check, which knows the allowed range.
         const double v = parseDouble(key, value, origin);
         if (v < range.min || v > range.max)
           fail(origin, key, value, "out of range, allowed " + rangeText(range));
         *field = v;
       },
       [=] { return *field ? formatDouble(**field) : std::string(); }});
}

void ConfigSchema::addBool(const std::string& key, bool* field, const std::string& doc) {
  add({key, doc, "true or false",
       [=](const std::string& value, const std::string& origin) {
         const std::string v = trim(value);
         if (v == "true" || v == "1" || v == "yes" || v == "on") {
           *field = true;
         } else if (v == "false" || v == "0" || v == "no" || v == "off") {
           *field = false;
         } else {
           fail(origin, key, value, "not a boolean, allowed true/false");
         }
       },
       [=] { return std::string(*field ? "true" : "false"); }});
}

void ConfigSchema::addString(const std::string& key, std::string* field, const std::string& doc) {
  add({key, doc, "a string",
       [=](const std::string& value, const std::string&) { *field = trim(value); },
       [=] { return *field; }});
}

void ConfigSchema::addChoice(const std::string& key, std::string* field, const std::string& doc,
                             std::vector<std::string> allowed) {
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  add({key, doc, "one of " + list,
       [=](const std::string& value, const std::string& origin) {
         const std::string v = trim(value);
         if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
           fail(origin, key, value, "allowed values: " + list);
         *field = v;
       },
       [=] { return *field; }});
}

std::string ConfigSchema::trimmed(const std::string& s) {
  return trim(s);
}

void ConfigSchema::addDegrees(const std::string& key, double* field_rad, const std::string& doc,
                              Range range_deg) {
  constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
  // The text as given is kept, so the effective .ini shows "90", not 89.99999999999999.
  auto given_deg = std::make_shared<double>(*field_rad / kRadPerDeg);
  add({key, doc, "degrees in " + rangeText(range_deg),
       [=](const std::string& value, const std::string& origin) {
         const double v = parseDouble(key, value, origin);
         if (v < range_deg.min || v > range_deg.max)
           fail(origin, key, value, "out of range, allowed " + rangeText(range_deg) + " deg");
         *given_deg = v;
         *field_rad = v * kRadPerDeg;
       },
       [=] {
         return formatDouble(*given_deg * kRadPerDeg == *field_rad ? *given_deg
                                                                   : *field_rad / kRadPerDeg);
       }});
}

void ConfigSchema::addPath(const std::string& key, std::string* field, const std::string& doc) {
  Entry e{key, doc, "a file path (relative to the .ini file)",
          [=](const std::string& value, const std::string&) { *field = trim(value); },
          [=] { return *field; }};
  e.is_path = true;
  add(std::move(e));
}

void ConfigSchema::load(const std::string& ini_file, const std::vector<std::string>& overrides) {
  po::options_description desc;
  for (const Entry& e : entries_) desc.add_options()(e.key.c_str(), po::value<std::string>());

  // Overrides are parsed first: Program_options keeps the first value stored for a key.
  std::vector<std::pair<std::string, std::string>> values;  // key, value; overrides first
  std::map<std::string, std::string> origin;
  for (const std::string& kv : overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("--set '" + kv + "': expected key=value");
    const std::string key = trim(kv.substr(0, eq));
    if (!hasKey(key)) throw ConfigError("--set '" + kv + "': unknown key '" + key + "'");
    values.emplace_back(key, kv.substr(eq + 1));
    origin[key] = "--set";
  }

  std::filesystem::path ini_dir = std::filesystem::current_path();
  if (!ini_file.empty()) {
    std::ifstream in(ini_file);
    if (!in) throw ConfigError(ini_file + ": cannot open the configuration file");
    ini_dir = std::filesystem::absolute(ini_file).parent_path();
    po::variables_map vm;
    try {
      po::store(po::parse_config_file(in, desc, /*allow_unregistered=*/false), vm);
    } catch (const po::unknown_option& e) {
      throw ConfigError(ini_file + ": unknown key '" + e.get_option_name() +
                        "' (see `cosim run --help` for the keys)");
    } catch (const po::error& e) {
      throw ConfigError(ini_file + ": " + e.what());
    }
    for (const Entry& entry : entries_) {
      if (vm.count(entry.key) && !origin.count(entry.key)) {
        std::string value = vm[entry.key].as<std::string>();
        if (entry.is_path && !trim(value).empty() &&
            std::filesystem::path(trim(value)).is_relative())
          value = (ini_dir / trim(value)).lexically_normal().string();
        values.emplace_back(entry.key, value);
        origin[entry.key] = ini_file;
      }
    }
  }
  for (const auto& [key, value] : values) {
    const auto it = std::find_if(entries_.begin(), entries_.end(),
                                 [&](const Entry& e) { return e.key == key; });
    it->set(value, origin[key]);
  }
  // Relative paths given by --set resolve against the working directory.
  for (const Entry& e : entries_) {
    if (!e.is_path) continue;
    const std::string v = e.get();
    if (!v.empty() && std::filesystem::path(v).is_relative())
      e.set(std::filesystem::absolute(v).lexically_normal().string(), "--set");
  }
}

std::string ConfigSchema::effectiveIni() const {
  std::ostringstream os;
  os << "# Effective configuration written by cosim: every key with the value used.\n";
  std::string section;
  for (const Entry& e : entries_) {
    const auto dot = e.key.find('.');
    const std::string sec = dot == std::string::npos ? "" : e.key.substr(0, dot);
    const std::string name = dot == std::string::npos ? e.key : e.key.substr(dot + 1);
    if (sec != section) {
      os << "\n[" << sec << "]\n";
      section = sec;
    }
    os << "# " << e.doc << " (" << e.allowed << ")\n" << name << " = " << e.get() << "\n";
  }
  return os.str();
}

std::map<std::string, std::string> ConfigSchema::values() const {
  std::map<std::string, std::string> out;
  for (const Entry& e : entries_) out[e.key] = e.get();
  return out;
}

std::string ConfigSchema::describe() const {
  std::ostringstream os;
  for (const Entry& e : entries_)
    os << "  " << std::left << std::setw(40) << e.key << e.doc << " (" << e.allowed << "; default "
       << e.get() << ")\n";
  return os.str();
}

}  // namespace canyon::cosim
