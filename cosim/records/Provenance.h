#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

// Which code made a result: the project version, the git state of the source tree at build
// time, the build type, the compiler and the instruction set the binary was compiled for. Fixed
// per build (records of one build stay byte-identical across runs); `cosim --version` prints
// them, and they go into summary.json ("provenance"), the root attributes of records.h5 and
// dataset files, and the models `cosim train` writes.
namespace canyon::cosim {

struct BuildProvenance {
  std::string version;         ///< the project version (CMake project())
  std::string git_describe;    ///< `git describe --always --dirty` at build time, or "unknown"
  std::string git_commit;      ///< the full commit hash, or "unknown"
  std::string source_dirty;    ///< "yes" (uncommitted changes), "no", or "unknown" (no git)
  std::string build_type;      ///< CMAKE_BUILD_TYPE
  std::string compiler;        ///< compiler id and version
  std::string compiler_flags;  ///< CMAKE_CXX_FLAGS and those of the build type
  std::string
      instruction_set;  ///< from the compiler's predefined macros, e.g. "x86-64 sse2 avx2 fma"

  /// (name, value) in a fixed order: the names of the JSON members and HDF5 attributes.
  std::vector<std::pair<std::string, std::string>> fields() const;
};

/// This binary's provenance.
const BuildProvenance& buildProvenance();

/// The running CPU's support of the instruction sets that matter here
/// (__builtin_cpu_supports), e.g. "sse2 sse4.2 avx avx2 fma": a fact of the machine, not the
/// build, so it goes into `--version` and summary.json only.
std::string cpuSupportText();

/// The text of `cosim --version`.
std::string versionText();

/// summary.json's "provenance" object: fields() plus "cpu_supports".
nlohmann::ordered_json provenanceJson();

/// One line "key=value; key=value ..." of fields() (model files).
std::string provenanceLine();

}  // namespace canyon::cosim
