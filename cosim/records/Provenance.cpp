#include "cosim/records/Provenance.h"

#include "cosim/BuildProvenance.h"  // generated at build time (cmake/BuildProvenance.cmake)

namespace canyon::cosim {
namespace {

/// The instruction-set extensions this translation unit is compiled for (every module shares
/// the project's flags, so it is the binary's).
std::string compiledInstructionSet() {
  std::string s;
  const auto add = [&s](const char* name) { s += (s.empty() ? "" : " ") + std::string(name); };
#if defined(__x86_64__)
  add("x86-64");
#elif defined(__aarch64__)
  add("aarch64");
#else
  add("other");
#endif
#ifdef __SSE2__
  add("sse2");
#endif
#ifdef __SSE4_2__
  add("sse4.2");
#endif
#ifdef __AVX__
  add("avx");
#endif
#ifdef __AVX2__
  add("avx2");
#endif
#ifdef __FMA__
  add("fma");
#endif
#ifdef __AVX512F__
  add("avx512f");
#endif
#ifdef __AVX512VL__
  add("avx512vl");
#endif
#ifdef __AVX512BW__
  add("avx512bw");
#endif
#ifdef __AVX512DQ__
  add("avx512dq");
#endif
#ifdef __ARM_NEON
  add("neon");
#endif
  return s;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> BuildProvenance::fields() const {
  return {{"version", version},
          {"git_describe", git_describe},
          {"git_commit", git_commit},
          {"source_dirty", source_dirty},
          {"build_type", build_type},
          {"compiler", compiler},
          {"compiler_flags", compiler_flags},
          {"instruction_set", instruction_set}};
}

const BuildProvenance& buildProvenance() {
  static const BuildProvenance p{CANYON_PROVENANCE_VERSION,    CANYON_PROVENANCE_GIT_DESCRIBE,
                                 CANYON_PROVENANCE_GIT_COMMIT, CANYON_PROVENANCE_GIT_DIRTY,
                                 CANYON_PROVENANCE_BUILD_TYPE, CANYON_PROVENANCE_COMPILER,
                                 CANYON_PROVENANCE_FLAGS,      compiledInstructionSet()};
  return p;
}

std::string cpuSupportText() {
  std::string s;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  const auto add = [&s](bool has, const char* name) {
    if (has) s += (s.empty() ? "" : " ") + std::string(name);
  };
  add(__builtin_cpu_supports("sse2"), "sse2");
  add(__builtin_cpu_supports("sse4.2"), "sse4.2");
  add(__builtin_cpu_supports("avx"), "avx");
  add(__builtin_cpu_supports("avx2"), "avx2");
  add(__builtin_cpu_supports("fma"), "fma");
  add(__builtin_cpu_supports("avx512f"), "avx512f");
  add(__builtin_cpu_supports("avx512vl"), "avx512vl");
  add(__builtin_cpu_supports("avx512bw"), "avx512bw");
  add(__builtin_cpu_supports("avx512dq"), "avx512dq");
#else
  s = "unknown";
#endif
  return s.empty() ? "none of sse2..avx512" : s;
}

std::string versionText() {
  const BuildProvenance& p = buildProvenance();
  std::string t = "cosim (canyon-cosim) " + p.version + "\n";
  t += "  source:          " + p.git_describe + " (commit " + p.git_commit + ")";
  if (p.source_dirty == "yes") t += ", built with uncommitted changes";
  if (p.source_dirty == "unknown") t += ", not built from a git checkout";
  t += "\n  build type:      " + p.build_type + "\n";
  t += "  compiler:        " + p.compiler + "\n";
  t += "  flags:           " + (p.compiler_flags.empty() ? "(none)" : p.compiler_flags) + "\n";
  t += "  instruction set: " + p.instruction_set + " (compiled for)\n";
  t += "  this CPU:        " + cpuSupportText() + "\n";
  return t;
}

nlohmann::ordered_json provenanceJson() {
  nlohmann::ordered_json j;
  for (const auto& [name, value] : buildProvenance().fields()) j[name] = value;
  j["cpu_supports"] = cpuSupportText();
  return j;
}

std::string provenanceLine() {
  std::string s;
  for (const auto& [name, value] : buildProvenance().fields())
    s += (s.empty() ? "" : "; ") + name + "=" + value;
  return s;
}

}  // namespace canyon::cosim
