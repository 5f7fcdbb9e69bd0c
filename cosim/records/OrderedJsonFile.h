#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

// nlohmann::ordered_json to and from the JSON files cosim keeps (summary.json, job lists, failure
// records, sweep.json). ordered_json keeps members in insertion order, so the files diff cleanly.
namespace canyon::cosim {

/// Parses `text`; malformed JSON throws std::runtime_error "SOURCE:LINE:COLUMN: invalid JSON: WHY".
nlohmann::ordered_json parseJson(const std::string& text, const std::string& source);
/// Reads and parses a file; throws std::runtime_error naming the file (and the place, as above).
nlohmann::ordered_json readJsonFile(const std::filesystem::path& path);

/// The text of a file cosim writes: two-space indent, members in insertion order, a final
/// newline. Bytes that are not UTF-8 (a path, a message) become U+FFFD instead of throwing.
std::string jsonFileText(const nlohmann::ordered_json& j);

/// Member `key` of `j`; nullptr when absent or `j` is not an object.
const nlohmann::ordered_json* member(const nlohmann::ordered_json& j, const std::string& key);
/// The string member `key` of `j`; "" when absent or not a string (files other tools wrote).
std::string memberText(const nlohmann::ordered_json& j, const std::string& key);

}  // namespace canyon::cosim
