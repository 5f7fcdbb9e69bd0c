#pragma once

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cosim/records/OrderedJsonFile.h"

// A validator for the subset of JSON Schema (draft-07) that docs/summary.schema.json uses:
// type (a name or a list; "integer" = a whole number), enum (of strings), minimum, maximum,
// exclusiveMinimum, exclusiveMaximum (numbers, as in draft-06 and later),
// required, properties, additionalProperties (true/false or a schema), $ref to
// "#/definitions/NAME". Any other keyword is reported, so the schema cannot silently rely on what
// is not checked.
namespace canyon::cosim::testing {

using nlohmann::ordered_json;

inline bool hasType(const ordered_json& v, const std::string& t) {
  if (t == "null") return v.is_null();
  if (t == "number") return v.is_number();
  // JSON Schema's integer is a value, not a spelling: 2.0 is one too.
  if (t == "integer")
    return v.is_number_integer() ||
           (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
  if (t == "string") return v.is_string();
  if (t == "object") return v.is_object();
  if (t == "array") return v.is_array();
  if (t == "boolean") return v.is_boolean();
  return false;
}

/// The elements of `j` when it is an array, else none (iterating a scalar would yield itself).
inline const ordered_json& elements(const ordered_json& j) {
  static const ordered_json kNone = ordered_json::array();
  return j.is_array() ? j : kNone;
}

/// Appends "path: problem" for every violation of `schema` by `value` to `errors`.
inline void checkSchema(const ordered_json& schema, const ordered_json& value,
                        const ordered_json& root, const std::string& path,
                        std::vector<std::string>* errors) {
  static const std::set<std::string> kIgnored = {"$schema",     "$id",         "title",
                                                 "description", "definitions", "$comment"};
  static const std::set<std::string> kKnown = {"type",
                                               "enum",
                                               "minimum",
                                               "maximum",
                                               "exclusiveMinimum",
                                               "exclusiveMaximum",
                                               "required",
                                               "properties",
                                               "additionalProperties",
                                               "$ref"};
  if (!schema.is_object()) {
    errors->push_back(path + ": the schema is not an object");
    return;
  }
  for (const auto& [k, v] : schema.items())
    if (!kIgnored.count(k) && !kKnown.count(k))
      errors->push_back(path + ": schema keyword '" + k + "' is not supported by the checker");
  if (const ordered_json* ref = member(schema, "$ref")) {
    const std::string prefix = "#/definitions/";
    const std::string r = memberText(schema, "$ref");
    const ordered_json* definitions = member(root, "definitions");
    const ordered_json* target = r.rfind(prefix, 0) == 0 && definitions
                                     ? member(*definitions, r.substr(prefix.size()))
                                     : nullptr;
    if (!target) {
      errors->push_back(path + ": unresolved $ref " + ref->dump());
      return;
    }
    checkSchema(*target, value, root, path, errors);
  }
  if (const ordered_json* type = member(schema, "type")) {
    bool ok = type->is_string() && hasType(value, type->get<std::string>());
    for (const ordered_json& t : elements(*type))
      ok = ok || (t.is_string() && hasType(value, t.get<std::string>()));
    if (!ok) {
      errors->push_back(path + ": wrong type (value " + value.dump() + ")");
      return;
    }
  }
  if (const ordered_json* e = member(schema, "enum")) {
    bool ok = false;
    for (const ordered_json& allowed : elements(*e))
      ok = ok || (value.is_string() && allowed == value);
    if (!ok) errors->push_back(path + ": " + value.dump() + " is not one of the enum");
  }
  if (value.is_number()) {
    if (const ordered_json* m = member(schema, "minimum"))
      if (value.get<double>() < m->get<double>()) errors->push_back(path + ": below the minimum");
    if (const ordered_json* m = member(schema, "maximum"))
      if (value.get<double>() > m->get<double>()) errors->push_back(path + ": above the maximum");
    if (const ordered_json* m = member(schema, "exclusiveMinimum"))
      if (value.get<double>() <= m->get<double>())
        errors->push_back(path + ": not above the exclusive minimum");
    if (const ordered_json* m = member(schema, "exclusiveMaximum"))
      if (value.get<double>() >= m->get<double>())
        errors->push_back(path + ": not below the exclusive maximum");
  }
  if (!value.is_object()) return;
  if (const ordered_json* req = member(schema, "required"))
    for (const ordered_json& k : elements(*req))
      if (!k.is_string() || !member(value, k.get<std::string>()))
        errors->push_back(path + ": required key " + k.dump() + " missing");
  const ordered_json* props = member(schema, "properties");
  const ordered_json* additional = member(schema, "additionalProperties");
  for (const auto& [k, v] : value.items()) {
    const ordered_json* sub = props ? member(*props, k) : nullptr;
    if (sub) {
      checkSchema(*sub, v, root, path + "." + k, errors);
    } else if (additional && additional->is_boolean() && !additional->get<bool>()) {
      errors->push_back(path + ": key '" + k + "' is not in the schema");
    } else if (additional && additional->is_object()) {
      checkSchema(*additional, v, root, path + "." + k, errors);  // a schema for the others
    }
  }
}

/// The problems of `value` against the whole schema document `schema` (empty = valid).
inline std::vector<std::string> schemaErrors(const ordered_json& schema,
                                             const ordered_json& value) {
  std::vector<std::string> errors;
  checkSchema(schema, value, schema, "summary", &errors);
  return errors;
}

}  // namespace canyon::cosim::testing
