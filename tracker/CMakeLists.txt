# tracker: the receiver. It consumes measurements only: it links the radio part of channel/,
# never the ray tracer. One library per stage, in the order the data flows:
#   canyon_tracker_common - common/: option messages, percentiles, the stage stopwatch
#   canyon_fmomp          - fmomp/: F-MOMP channel tracking per array and over the four arrays
#   canyon_localization   - localization/: orientation compensation, path selection, WLS, the
#                           clock, the fused 4-array pose (reads F-MOMP's estimates)
#   canyon_filters        - filters/: the EKF and UKF baselines (read the localisation's types)
#   canyon_tracker        - all three, the name the applications and the installed package link
# A stage links only the stages before it, so a call against the flow does not link
# (--no-undefined, cmake/CanyonModule.cmake).
canyon_module_library(canyon_tracker_common
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/common/*.h)

# FMompKernels.h is shared by the FMomp*.cpp translation units only: internal, not installed.
canyon_module_library(canyon_fmomp
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/fmomp/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/fmomp/*.h
  INTERNAL_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/fmomp/FMompKernels.h
  PUBLIC canyon_radio canyon_tracker_common Eigen3::Eigen OpenMP::OpenMP_CXX)

canyon_module_library(canyon_localization
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/localization/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/localization/*.h
  PUBLIC canyon_fmomp canyon_radio canyon_tracker_common Eigen3::Eigen)

canyon_module_library(canyon_filters
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/filters/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/filters/*.h
  PUBLIC canyon_localization canyon_radio canyon_tracker_common Eigen3::Eigen)

# No sources of its own: an INTERFACE library over the three stages.
canyon_module_library(canyon_tracker
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  PUBLIC canyon_fmomp canyon_localization canyon_filters)

# tracker/nets: VO-ChAT and VP-ChAT in LibTorch. Torch stays PRIVATE: the public headers of
# tracker/nets/ are plain C++/Eigen, so only these sources pay for the LibTorch headers.
# ChatModules.h includes LibTorch: internal, not installed.
canyon_module_library(canyon_nets
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/nets/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/nets/*.h
  INTERNAL_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/nets/ChatModules.h
  PUBLIC canyon_tracker
  PRIVATE ${TORCH_LIBRARIES})

# tracker/pipeline: the receiver after F-MOMP (orientation -> WLS -> EKF -> VP-ChAT -> UKF), the
# one chain the closed loop, the training replay and the tests run.
canyon_module_library(canyon_pipeline
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.h
  PUBLIC canyon_nets)
