#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

// The tests' way to read a whole file the code under test wrote (binary: bytes as written).
namespace canyon::cosim::testing {

/// The file's bytes; empty when it cannot be opened.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace canyon::cosim::testing
