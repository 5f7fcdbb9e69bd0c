#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

// The mapping between the scenario .ini file and the options structs: every key is bound to one
// field of one struct, with its type, allowed range and documentation. The .ini syntax and the
// unknown-key check come from Boost.Program_options; values are converted and range-checked here
// so that every error names the file, the key, the value and what is allowed.
namespace canyon::cosim {

/// Bad configuration: the message names the file and key, and what is allowed.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Allowed closed interval of a numeric key.
struct ConfigRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

class ConfigSchema {
 public:
  using Range = ConfigRange;

  void addDouble(const std::string& key, double* field, const std::string& doc, Range range = {});
  void addInt(const std::string& key, int* field, const std::string& doc, Range range = {});
  void addUint64(const std::string& key, std::uint64_t* field, const std::string& doc);
  void addBool(const std::string& key, bool* field, const std::string& doc);
  void addString(const std::string& key, std::string* field, const std::string& doc);
  /// Comma-separated integers, each in `range`.
  void addIntList(const std::string& key, std::vector<int>* field, const std::string& doc,
                  Range range = {});
  /// Comma-separated names (white space trimmed); an empty value is the empty list.
  void addStringList(const std::string& key, std::vector<std::string>* field,
                     const std::string& doc);
  /// A number in `range`, or an empty value for none (written back empty).
  void addOptionalDouble(const std::string& key, std::optional<double>* field,
                         const std::string& doc, Range range = {});
  /// A string restricted to `allowed`.
  void addChoice(const std::string& key, std::string* field, const std::string& doc,
                 std::vector<std::string> allowed);
  /// An angle given in degrees in the file (key ending in _deg), stored in radians.
  void addDegrees(const std::string& key, double* field_rad, const std::string& doc,
                  Range range_deg = {});
  /// One of a fixed set of named values of an enum.
  template <class E>
  void addEnum(const std::string& key, E* field, const std::string& doc,
               std::vector<std::pair<std::string, E>> values) {
    std::string list;
    for (const auto& v : values) list += (list.empty() ? "" : ", ") + v.first;
    add({key, doc, "one of " + list,
         [=](const std::string& value, const std::string& origin) {
           for (const auto& v : values)
             if (v.first == trimmed(value)) {
               *field = v.second;
               return;
             }
           throw ConfigError(origin + ": key '" + key + "' = '" + value +
                             "': allowed values: " + list);
         },
         [=] {
           for (const auto& v : values)
             if (v.second == *field) return v.first;
           return std::string("?");
         }});
  }
  /// A file name; relative values are resolved against the directory of the .ini file.
  void addPath(const std::string& key, std::string* field, const std::string& doc);

  /// Reads `ini_file` (if not empty) and then applies `overrides` ("key=value", they win over the
  /// file). Throws ConfigError on unknown keys, malformed values or out-of-range values.
  void load(const std::string& ini_file, const std::vector<std::string>& overrides);

  /// The effective configuration as an .ini text that `load` reads back to the same values.
  std::string effectiveIni() const;
  /// Every key with its value as effectiveIni() writes it.
  std::map<std::string, std::string> values() const;
  /// Keys and documentation, for `--help`.
  std::string describe() const;
  bool hasKey(const std::string& key) const;

 private:
  struct Entry {
    std::string key;
    std::string doc;
    std::string allowed;  ///< human-readable allowed range, for messages and --help
    std::function<void(const std::string& value, const std::string& origin)> set;
    std::function<std::string()> get;
    bool is_path = false;
  };
  void add(Entry entry);
  static std::string trimmed(const std::string& s);
  std::vector<Entry> entries_;
};

}  // namespace canyon::cosim
