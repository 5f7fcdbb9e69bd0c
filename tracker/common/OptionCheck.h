#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

// The message every tracker options struct's IsValid gives: "<Type>::<field> = <value> must be
// <range>", with the value at full precision.
namespace canyon::tracker::detail {

inline bool failOption(std::string* why, const char* type, const char* field, double value,
                       const char* range) {
  if (why != nullptr) {
    std::ostringstream os;
    os.precision(17);
    os << type << "::" << field << " = " << value << " must be " << range;
    *why = os.str();
  }
  return false;
}

inline bool positiveFinite(double v) {
  return std::isfinite(v) && v > 0.0;
}

/// The one way a constructor checks its options, in every build type: throws
/// std::invalid_argument("<who>: <IsValid's message naming the field>").
template <class Options>
void requireValid(const Options& options, const char* who) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(std::string(who) + ": " + why);
}

}  // namespace canyon::tracker::detail
