# The ns-3 adapter (docs/ns3.md): cosim's per-path channel and the tracker's beams inside ns-3's
# spectrum model. Built when ns-3 3.37 is found (CANYON_NS3, the top-level option).
#
# ns-3.37's headers do not compile as C++20 (singleton.h), and every canyon library's headers
# ask for C++20. So the ns-3 side (canyon_ns3, the program) is C++17 and never includes a canyon
# header, and the cosim side (canyon_ns3_cosim: records.h5, the lockstep run) is C++20 and
# includes no ns-3 header; they meet in LinkTypes.h and CosimSide.h, plain C++17 types.

# GCC 12 flags ns-3's own SimpleRefCount::Unref (inlined from simple-ref-count.h) with
# -Wuse-after-free, a false positive of its inlining: off for the targets that include ns-3.
set(canyon_ns3_flags "")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
  set(canyon_ns3_flags -Wno-use-after-free)
endif()

# The ns-3 side.
add_library(canyon_ns3 STATIC CanyonPathChannelModel.cc ArraySpectrumPhy.cc CanyonArrays.cc
                              LinkScene.cc)
set_target_properties(canyon_ns3 PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                            POSITION_INDEPENDENT_CODE ON)
target_include_directories(canyon_ns3 PUBLIC ${CANYON_SOURCE_DIR})
target_link_libraries(canyon_ns3
  PUBLIC ns3::libspectrum ns3::libantenna ns3::libmobility ns3::libpropagation ns3::libnetwork
         ns3::libcore
  PRIVATE canyon_warnings)
target_compile_options(canyon_ns3 PUBLIC ${canyon_ns3_flags})
add_library(canyon::ns3 ALIAS canyon_ns3)

# The cosim side: C++20, linked privately so that C++20 does not reach the ns-3 side.
add_library(canyon_ns3_cosim STATIC CosimSide.cpp)
target_include_directories(canyon_ns3_cosim PUBLIC ${CANYON_SOURCE_DIR})
target_link_libraries(canyon_ns3_cosim PRIVATE canyon_cosim canyon_warnings)

# canyon-ns3 replay | lockstep: the example and the two ways to run (docs/ns3.md).
add_executable(canyon-ns3 canyon_ns3_main.cc LinkOutput.cc)
set_target_properties(canyon-ns3 PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_link_libraries(canyon-ns3 PRIVATE canyon_ns3 canyon_ns3_cosim canyon_warnings)
target_compile_definitions(canyon-ns3 PRIVATE CANYON_PYTHON="${canyon_python_default}"
                                              CANYON_SOURCE_DIR="${CANYON_SOURCE_DIR}")
