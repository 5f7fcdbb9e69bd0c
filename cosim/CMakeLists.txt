# cosim: SUMO coupling, step loop, configuration, records and the `cosim` command line.
# The application: a static library that is not installed (docs/library.md); only the `cosim`
# executable is.
canyon_module_library(canyon_cosim NO_INSTALL
  SOURCES_GLOB ${CMAKE_CURRENT_SOURCE_DIR}/*/[A-Z]*.cpp
  PUBLIC canyon_driver_model canyon_channel canyon_bounds canyon_tracker canyon_nets canyon_pipeline
         Boost::program_options nlohmann_json::nlohmann_json
         ${SUMO_LIBSUMO} ${SUMO_LIBTRACI} Threads::Threads)
target_include_directories(canyon_cosim SYSTEM PUBLIC ${SUMO_INCLUDE_DIR})
# HDF5 (trajectory files) stays inside TrajectoryFile.cpp; tinyxml2 reads lane shapes of a net;
# NLopt minimises the driver calibration's mismatch (calibration/DriverFit.cpp).
target_link_libraries(canyon_cosim PRIVATE HDF5::HDF5 tinyxml2::tinyxml2 NLopt::nlopt)
target_compile_definitions(canyon_cosim PUBLIC CANYON_SOURCE_DIR="${CANYON_SOURCE_DIR}"
                                              CANYON_PYTHON="${canyon_python_default}")

add_executable(cosim main.cpp)
target_link_libraries(cosim PRIVATE canyon_cosim canyon_warnings)
file(RELATIVE_PATH cosim_bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(cosim PROPERTIES INSTALL_RPATH "$ORIGIN/${cosim_bin_to_lib}"
                                       INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS cosim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
