# tracker: consumes measurements only. Links the radio part of channel/, never the ray tracer.
# FMompKernels.h is shared by the FMomp*.cpp translation units only: internal, not installed.
canyon_module_library(canyon_tracker
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/*.h
  INTERNAL_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/FMompKernels.h
  PUBLIC canyon_radio Eigen3::Eigen OpenMP::OpenMP_CXX)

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
