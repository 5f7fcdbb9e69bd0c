# channel/ is two targets so that the linker enforces the dependency rule of docs/design.md:
#   canyon_radio   - channel/radio/: what the receiver may know: arrays, pilots, pulse, beams,
#                    receive windows, the measurements' type. The tracker links this one only.
#   canyon_channel - the truth side: channel/ (the path and traffic types, PathSource),
#                    channel/raytrace/ (scene, materials, image-method tracer, diffuse
#                    scattering, diffraction), channel/sources/ (outside truth: the authors'
#                    export, MATLAB files, path CSVs, synthetic traffic) and channel/synthesis/
#                    (the measurement synthesizer, the receiver clock error and the noise
#                    streams; they see true paths and true values).
#                    Ground truth; the tracker never links or includes it.
# Shared module libraries link with --no-undefined (cmake/CanyonModule.cmake), so a tracker
# that called into the truth side would not link; tests/check_tracker_includes.cmake and the
# test tracker_links_no_ground_truth are the second guards.
canyon_module_library(canyon_radio
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/radio/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/radio/*.h
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
canyon_module_library(canyon_channel
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/raytrace/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sources/*.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/synthesis/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/*.h ${CMAKE_CURRENT_SOURCE_DIR}/raytrace/*.h
               ${CMAKE_CURRENT_SOURCE_DIR}/sources/*.h ${CMAKE_CURRENT_SOURCE_DIR}/synthesis/*.h
  PUBLIC canyon_radio Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE tinyxml2::tinyxml2 ZLIB::ZLIB)
# canyon_bounds - channel/bounds/: Cramer-Rao bounds of the channel parameters and the pose
#                 from the true paths and the step's measurement model (truth side, metrics
#                 only; docs/crlb.md). Installed as canyon::bounds, for a host simulator's own
#                 metrics.
canyon_module_library(canyon_bounds
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/bounds/*.cpp
  HEADERS_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/bounds/*.h
  PUBLIC canyon_channel Eigen3::Eigen)
