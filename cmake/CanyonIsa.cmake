# The instruction set the binaries are built for (CANYON_ISA, -march=<value> on every target).
#
# Default x86-64-v3 (AVX, AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE: every x86-64 CPU since Intel
# Haswell, 2013, and AMD Excavator, 2015). Eigen picks its packet width from compiler macros, so
# the hot loops (F-MOMP, the radio, the bound) only get 256-bit FMA kernels when whole
# translation units are built for them: a single baseline for the release build, instead of
# runtime dispatch (which would need every Eigen-using file built twice with hidden visibility).
# Older CPUs use the `portable` preset (CANYON_ISA=x86-64: SSE2). `native` (-march=native) adds
# what this CPU has beyond v3 (AVX-512 here) and runs on this CPU only. `none` adds no -march.
#
# Floating-point contraction is off (-ffp-contract=off; GCC's default is fast): with FMA, GCC
# fuses a*b+c wherever it sees it, and what it sees depends on inlining, so the same source
# would round differently when inlined elsewhere (another library, a consumer of the installed
# headers, LTO). Eigen's packet kernels keep their explicit FMA instructions (pmadd): the ds1
# import costs the same CPU with and without it (farm-bench A/B, 1.01, within the noise).
# Shared libraries also bind their own copies of header templates (CanyonModule.cmake,
# -Bsymbolic-functions), so `cosim`, the Python module and the tests compute alike.
set(CANYON_ISA "x86-64-v3" CACHE STRING
    "Instruction set of the binaries (-march=): x86-64-v3 (AVX2 + FMA, default), x86-64 (SSE2, portable), native, none")
set_property(CACHE CANYON_ISA PROPERTY STRINGS x86-64-v3 x86-64 native none)
option(CANYON_ISA_CHECK_HOST
       "Stop at configure time when this machine's CPU cannot run CANYON_ISA=x86-64-v3 binaries" ON)

if(NOT CANYON_ISA STREQUAL "none")
  if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    message(FATAL_ERROR "CANYON_ISA=${CANYON_ISA} is an x86-64 level, but the target processor "
                        "is ${CMAKE_SYSTEM_PROCESSOR}: configure with -DCANYON_ISA=none")
  endif()
  include(CheckCXXCompilerFlag)
  string(MAKE_C_IDENTIFIER "CANYON_CXX_HAS_MARCH_${CANYON_ISA}" _canyon_isa_flag_ok)
  check_cxx_compiler_flag(-march=${CANYON_ISA} ${_canyon_isa_flag_ok})
  if(NOT ${_canyon_isa_flag_ok})
    message(FATAL_ERROR "the compiler (${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}) "
                        "does not accept -march=${CANYON_ISA} (GCC >= 11 and Clang >= 12 do); "
                        "use the portable preset: cmake --preset portable")
  endif()
  if(CANYON_ISA STREQUAL "x86-64-v3" AND CANYON_ISA_CHECK_HOST AND NOT CMAKE_CROSSCOMPILING)
    # Built without -march, so that it runs (and answers) on any x86-64 CPU.
    set(_canyon_isa_src ${CMAKE_BINARY_DIR}/CMakeFiles/canyon_isa_check.cpp)
    file(WRITE ${_canyon_isa_src}
         "int main() {\n  __builtin_cpu_init();\n"
         "  return __builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\") &&\n"
         "         __builtin_cpu_supports(\"bmi2\") && __builtin_cpu_supports(\"f16c\") ? 0 : 1;\n}\n")
    try_run(_canyon_isa_run _canyon_isa_compile ${CMAKE_BINARY_DIR}/CMakeFiles/canyon_isa_check
            ${_canyon_isa_src})
    if(NOT _canyon_isa_compile)
      message(FATAL_ERROR "could not build the CPU check of CANYON_ISA=x86-64-v3 "
                          "(__builtin_cpu_supports); use the portable preset: "
                          "cmake --preset portable")
    endif()
    if(NOT _canyon_isa_run EQUAL 0)
      message(FATAL_ERROR
              "this machine's CPU lacks AVX2 / FMA / BMI2 / F16C (x86-64-v3), which the release "
              "preset builds for: its binaries would stop with 'Illegal instruction'. Build the "
              "portable one instead (x86-64, SSE2; slower, same results up to rounding):\n"
              "  cmake --preset portable && cmake --build --preset portable -j\n"
              "  or CANYON_PRESET=portable scripts/main.sh (scripts/test.sh, scripts/build.sh)\n"
              "To build x86-64-v3 binaries for another machine here: -DCANYON_ISA_CHECK_HOST=OFF")
    endif()
  endif()
  add_compile_options(-march=${CANYON_ISA})
  set(CANYON_ISA_FLAG -march=${CANYON_ISA})
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-ffp-contract=off)
  list(APPEND CANYON_ISA_FLAG -ffp-contract=off)
endif()
message(STATUS "instruction set: CANYON_ISA=${CANYON_ISA}")
