cmake_minimum_required(VERSION 3.25)
project(canyon_cosim VERSION 0.1.0 LANGUAGES CXX)

# ccache, where installed, makes rebuilds of a clean tree cheap (CI, fresh clones).
find_program(CANYON_CCACHE ccache)
if(CANYON_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CANYON_CCACHE})
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CANYON_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(CANYON_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(CANYON_BUILD_TESTS "Build the GoogleTest suites" ON)
option(CANYON_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# The ns-3 adapter (adapters/ns3/, docs/ns3.md): AUTO builds it when ns-3 3.37 is found (Debian:
# libns3-dev, ns3, libgsl-dev), ON requires it, OFF skips it.
set(CANYON_NS3 AUTO CACHE STRING "Build the ns-3 adapter: AUTO (when ns-3 is found), ON, OFF")
set_property(CACHE CANYON_NS3 PROPERTY STRINGS AUTO ON OFF)
# Shared module libraries keep their private dependencies (LibTorch, tinyxml2, zlib) out of the
# installed package's link interface; static ones work too, with those found again by the
# package config (docs/library.md).
option(BUILD_SHARED_LIBS "Build the module libraries as shared libraries" ON)

# Warnings apply to the project's own targets only (third-party headers are SYSTEM).
add_library(canyon_warnings INTERFACE)
target_compile_options(canyon_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 -Wnon-virtual-dtor -Wno-unknown-pragmas)
# GCC 12 reports -Wrestrict false positives on `const char* + std::string` at -O2/-O3
# (GCC bug 105329); they would make every string concatenation an error under -Werror.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(canyon_warnings INTERFACE -Wno-restrict)
endif()
if(CANYON_WERROR)
  target_compile_options(canyon_warnings INTERFACE -Werror)
endif()
if(CANYON_SANITIZE)
  # -fno-sanitize-recover: a UBSan finding aborts the process, so it fails its test instead of
  # printing a line nobody reads. Leak reports inside Debian's libraries are suppressed by
  # cmake/lsan.supp (the asan test preset sets LSAN_OPTIONS; scripts/sanitize.sh).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
# -march for every target: x86-64-v3 by default (AVX2 + FMA), checked at configure time.
include(cmake/CanyonIsa.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(tinyxml2 REQUIRED)
find_package(NLopt REQUIRED)  # Debian libnlopt-dev: the driver calibration's optimiser
find_package(ZLIB REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS CXX)
# nlohmann_json (header-only): summary.json, job lists and sweep.json, in cosim/ only.
find_package(nlohmann_json 3 REQUIRED)
# LibTorch (Debian's 1.13): only tracker/nets/ sources include its headers.
find_package(Torch REQUIRED)
find_package(Threads REQUIRED)

# SUMO 1.15 from Debian ships no CMake package: locate its C++ libraries by hand.
find_path(SUMO_INCLUDE_DIR libsumo/libsumo.h REQUIRED)
find_library(SUMO_LIBSUMO libsumocpp.so REQUIRED)
find_library(SUMO_LIBTRACI libtracicpp.so REQUIRED)

# The Python interpreter of the plots (cosim trace --plot, report, train): the first of
# /usr/bin/python3 and the python3 on PATH that imports matplotlib and h5py, unless CANYON_PYTHON
# names one. The CANYON_PYTHON environment variable overrides it at run time.
set(CANYON_PYTHON "" CACHE FILEPATH "Python interpreter with matplotlib and h5py (plots)")
if(NOT CANYON_PYTHON)
  find_program(_canyon_py_path python3)
  foreach(candidate /usr/bin/python3 ${_canyon_py_path})
    if(NOT CANYON_PYTHON AND EXISTS ${candidate})
      execute_process(COMMAND ${candidate} -c "import matplotlib, h5py" RESULT_VARIABLE rc
                      OUTPUT_QUIET ERROR_QUIET)
      if(rc EQUAL 0)
        set(CANYON_PYTHON ${candidate} CACHE FILEPATH
            "Python interpreter with matplotlib and h5py (plots)" FORCE)
      endif()
    endif()
  endforeach()
  if(NOT CANYON_PYTHON)
    message(WARNING "no python3 with matplotlib and h5py found: plots will fail until one is "
                    "installed (apt-get install python3-matplotlib python3-h5py) or CANYON_PYTHON "
                    "names one")
  endif()
endif()
if(CANYON_PYTHON)
  set(canyon_python_default ${CANYON_PYTHON})
else()
  set(canyon_python_default /usr/bin/python3)
endif()
message(STATUS "plots use ${canyon_python_default}")

# Location of the committed scenarios and scripts, compiled into the binaries
# so that tests and `cosim` find them from any working directory.
set(CANYON_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
include(cmake/CanyonModule.cmake)

add_subdirectory(driver_model)
add_subdirectory(channel)
add_subdirectory(tracker)
add_subdirectory(cosim)
if(NOT CANYON_NS3 MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "CANYON_NS3 = '${CANYON_NS3}': allowed AUTO, ON, OFF")
endif()
if(NOT CANYON_NS3 STREQUAL "OFF")
  if(CANYON_NS3 STREQUAL "ON")
    find_package(ns3 3.37 REQUIRED)
  else()
    find_package(ns3 3.37 QUIET)
  endif()
  if(ns3_FOUND)
    message(STATUS "ns-3 ${ns3_VERSION} found: building the ns-3 adapter (adapters/ns3)")
    add_subdirectory(adapters/ns3)
  else()
    message(STATUS "ns-3 3.37 not found: the ns-3 adapter is not built (CANYON_NS3=AUTO)")
  endif()
endif()
# The Python module canyon_cosim (docs/python.md), built for the interpreter of the plots.
option(CANYON_BUILD_PYTHON "Build the Python module canyon_cosim (pybind11)" ON)
if(CANYON_BUILD_PYTHON)
  if(NOT Python3_EXECUTABLE)
    set(Python3_EXECUTABLE ${canyon_python_default})
  endif()
  add_subdirectory(python)
endif()

# `cmake --install`: the module libraries as the package canyon-cosim (targets canyon::radio,
# canyon::channel, canyon::tracker, canyon::nets, canyon::driver_model; headers under
# include/canyon-cosim/), the `cosim` executable and the scenarios (docs/library.md).
include(CMakePackageConfigHelpers)
install(EXPORT canyon-cosimTargets NAMESPACE canyon:: DESTINATION ${CANYON_INSTALL_CMAKEDIR})
set(CANYON_INSTALL_SCENARIODIR ${CANYON_INSTALL_DATADIR}/scenarios)
configure_package_config_file(cmake/canyon-cosimConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/canyon-cosimConfig.cmake
  INSTALL_DESTINATION ${CANYON_INSTALL_CMAKEDIR}
  PATH_VARS CANYON_INSTALL_INCLUDEDIR CANYON_INSTALL_SCENARIODIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/canyon-cosimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/canyon-cosimConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/canyon-cosimConfigVersion.cmake
        DESTINATION ${CANYON_INSTALL_CMAKEDIR})
# What `cosim` finds beside itself in the installed tree (cosim/config/ResourcePaths.h): the same
# layout as the source tree, so default.ini's model paths (../../results/models) hold.
install(DIRECTORY scenarios/ DESTINATION ${CANYON_INSTALL_SCENARIODIR})
install(FILES scripts/report.py scripts/plot_trace.py scripts/plot_loss.py
              scripts/plot_nets_eval.py scripts/plot_position_cdf.py
              scripts/plot_driver_calibration.py scripts/mcrb_budget.py
              scripts/check_mcrb_columns.py scripts/osm_route.py
        DESTINATION ${CANYON_INSTALL_DATADIR}/scripts)
# Bring your own map (docs/maps.md): the script runs its route choice osm_route.py beside it.
install(PROGRAMS scripts/osm_scenario.sh DESTINATION ${CANYON_INSTALL_DATADIR}/scripts)
install(FILES results/models/vochat.pt results/models/vpchat.pt results/models/README.md
        DESTINATION ${CANYON_INSTALL_DATADIR}/results/models)
install(FILES results/models-lane3/vochat.pt results/models-lane3/vpchat.pt
              results/models-lane3/vpchat_wls.pt results/models-lane3/README.md
        DESTINATION ${CANYON_INSTALL_DATADIR}/results/models-lane3)
install(FILES results/models-wide/vochat.pt results/models-wide/vpchat.pt
              results/models-wide/README.md
        DESTINATION ${CANYON_INSTALL_DATADIR}/results/models-wide)
install(DIRECTORY data/ DESTINATION ${CANYON_INSTALL_DATADIR}/data)

if(CANYON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CANYON_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
