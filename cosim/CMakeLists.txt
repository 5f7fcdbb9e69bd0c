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

# The build's provenance (cosim --version, summary.json, records.h5, datasets, models): the git
# state is read at every build (an edit of a tracked file makes it -dirty without touching git's
# index); the header is rewritten only when a fact changed (cmake/BuildProvenance.cmake), and
# only cosim/records/Provenance.cpp includes it.
set(canyon_provenance_header ${CMAKE_CURRENT_BINARY_DIR}/generated/cosim/BuildProvenance.h)
string(TOUPPER "${CMAKE_BUILD_TYPE}" canyon_build_type_upper)
add_custom_target(canyon_build_provenance
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CANYON_SOURCE_DIR} -DOUTPUT=${canyon_provenance_header}
          -DTEMPLATE=${CANYON_SOURCE_DIR}/cmake/BuildProvenance.h.in -DVERSION=${PROJECT_VERSION}
          -DBUILD_TYPE=$<CONFIG>
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
          "-DFLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${canyon_build_type_upper}}"
          -P ${CANYON_SOURCE_DIR}/cmake/BuildProvenance.cmake
  BYPRODUCTS ${canyon_provenance_header}
  COMMENT "Build provenance (git describe)" VERBATIM)
add_dependencies(canyon_cosim canyon_build_provenance)
target_include_directories(canyon_cosim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(cosim main.cpp)
target_link_libraries(cosim PRIVATE canyon_cosim canyon_warnings)
file(RELATIVE_PATH cosim_bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(cosim PROPERTIES INSTALL_RPATH "$ORIGIN/${cosim_bin_to_lib}"
                                       INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS cosim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
