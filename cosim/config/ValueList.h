#pragma once

#include <string>
#include <vector>

// Comma-separated value lists of the command line (`cosim sweep --speeds 30,60`, `cosim dataset
// --lanes 0,3`).
namespace canyon::cosim {

enum class ValueKind { kReal, kInt, kUint, kText };

/// Splits `text` at commas and canonicalises each value ("60.0" -> "60"). Throws ConfigError
/// naming `flag` on an empty, malformed or repeated value.
std::vector<std::string> parseValues(const std::string& flag, const std::string& text,
                                     ValueKind kind);

/// The shortest text that reads back as `v` ("0.2", "60", "1e-06"): the canonical form of a
/// real value, in value lists and in sweep.csv.
std::string formatNumber(double v);

/// `s` without leading and trailing blanks and tabs.
std::string trim(const std::string& s);

}  // namespace canyon::cosim
