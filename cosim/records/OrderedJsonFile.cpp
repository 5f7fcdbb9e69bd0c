#include "cosim/records/OrderedJsonFile.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace canyon::cosim {
namespace {

using nlohmann::ordered_json;

/// "LINE:COLUMN" of the 1-based byte offset `byte` in `text` (nlohmann reports bytes only).
std::string lineColumn(const std::string& text, std::size_t byte) {
  const std::size_t at = std::min(byte > 0 ? byte - 1 : 0, text.size());
  const auto line =
      1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  const std::size_t newline = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
  const std::size_t column = newline == std::string::npos ? at + 1 : at - newline;
  return std::to_string(line) + ":" + std::to_string(column);
}

/// nlohmann's message without its "[json.exception...] parse error at line L, column C: " lead:
/// the place is given once, in the SOURCE:LINE:COLUMN form of compilers.
std::string reason(const ordered_json::parse_error& e) {
  const std::string what = e.what();
  const std::size_t lead = what.find("parse error");
  const std::size_t colon = lead == std::string::npos ? lead : what.find(": ", lead);
  return colon == std::string::npos ? what : what.substr(colon + 2);
}

}  // namespace

ordered_json parseJson(const std::string& text, const std::string& source) {
  try {
    return ordered_json::parse(text);
  } catch (const ordered_json::parse_error& e) {
    throw std::runtime_error(source + ":" + lineColumn(text, e.byte) +
                             ": invalid JSON: " + reason(e));
  }
}

ordered_json readJsonFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseJson(ss.str(), path.string());
}

std::string jsonFileText(const ordered_json& j) {
  return j.dump(2, ' ', false, ordered_json::error_handler_t::replace) + "\n";
}

const ordered_json* member(const ordered_json& j, const std::string& key) {
  const auto it = j.find(key);  // end() for a value that is not an object
  return it == j.end() ? nullptr : &*it;
}

std::string memberText(const ordered_json& j, const std::string& key) {
  const ordered_json* m = member(j, key);
  return m && m->is_string() ? m->get<std::string>() : "";
}

}  // namespace canyon::cosim
