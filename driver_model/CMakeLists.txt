# driver_model: look-ahead steering model and lane geometry. Depends on Eigen only.
canyon_module_library(canyon_driver_model
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/*.h
  PUBLIC Eigen3::Eigen)
