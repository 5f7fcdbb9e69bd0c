# One GoogleTest executable per module and label. A file's suffix chooses its label:
#   *_test.cpp              -> label "unit"
#   *_integration_test.cpp  -> label "integration"
#   *_slow_test.cpp         -> label "slow" (CI may exclude with `ctest -LE slow`)
find_package(GTest REQUIRED)
include(GoogleTest)

function(canyon_module_tests module)
  file(GLOB all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  string(REPLACE "/" "_" name ${module})
  file(GLOB integration CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_integration_test.cpp)
  file(GLOB slow CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_slow_test.cpp)
  set(unit ${all})
  if(integration)
    list(REMOVE_ITEM unit ${integration})
  endif()
  if(slow)
    list(REMOVE_ITEM unit ${slow})
  endif()
  foreach(label unit integration slow)
    if(${label})
      set(exe test_${name}_${label})
      add_executable(${exe} ${${label}})
      target_link_libraries(${exe} PRIVATE ${ARGN} GTest::gtest_main canyon_warnings)
      target_compile_definitions(${exe} PRIVATE CANYON_SOURCE_DIR="${CANYON_SOURCE_DIR}"
                                 CANYON_DATA_DIR="${CANYON_SOURCE_DIR}/data"
                                 COSIM_EXECUTABLE="$<TARGET_FILE:cosim>")
      gtest_discover_tests(${exe} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endfunction()

# GCC 12's flow analysis under -fsanitize=address reports -Wmaybe-uninitialized inside
# libstdc++'s <regex> (std::function moved into its automaton's states): a false positive in the
# library's code, in the only sources that include <regex>. A warning there, not an error.
if(CANYON_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(cosim/Provenance_test.cpp cosim/Provenance_integration_test.cpp
                              cosim/Concurrency_integration_test.cpp
                              PROPERTIES COMPILE_OPTIONS -Wno-error=maybe-uninitialized)
endif()

canyon_module_tests(driver_model canyon_driver_model)
canyon_module_tests(channel/raytrace canyon_channel)
canyon_module_tests(channel/sources canyon_channel)
canyon_module_tests(channel/radio canyon_channel)
canyon_module_tests(channel/synthesis canyon_channel)
canyon_module_tests(channel/bounds canyon_bounds)
# The tracker tests make their measurements with the synthesizer (truth side, canyon_channel).
canyon_module_tests(tracker/fmomp canyon_fmomp canyon_channel)
canyon_module_tests(tracker/localization canyon_localization canyon_channel)
canyon_module_tests(tracker/filters canyon_filters canyon_channel)
canyon_module_tests(tracker/nets canyon_nets ${TORCH_LIBRARIES})
# With AVX (CANYON_ISA x86-64-v3) GCC 12 reports -Warray-bounds on Eigen's packet loads from a
# fixed-size 2-vector assigned to a dynamic one in these tests; a false positive, kept a warning.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(test_tracker_nets_unit PRIVATE -Wno-error=array-bounds)
endif()
canyon_module_tests(tracker/pipeline canyon_pipeline)
canyon_module_tests(cosim canyon_cosim)
# scripts/: the scenario maker osm_scenario.sh (it needs cosim and its config reader).
canyon_module_tests(scripts canyon_cosim)
if(TARGET canyon_ns3)  # the ns-3 adapter, when ns-3 is found (CANYON_NS3)
  add_subdirectory(adapters/ns3)
endif()

# docs/design.md's dependency rule, checked on the sources: the tracker sees measurements only.
add_test(NAME tracker_includes_no_ground_truth
         COMMAND ${CMAKE_COMMAND} -DDIR=${CANYON_SOURCE_DIR}/tracker
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tracker_includes.cmake)
set_tests_properties(tracker_includes_no_ground_truth PROPERTIES LABELS unit)
# The receiver interface (any receiver, ours or a Python one) sees no truth type either.
add_test(NAME receiver_interface_no_ground_truth
         COMMAND ${CMAKE_COMMAND}
                 "-DFILES=${CANYON_SOURCE_DIR}/cosim/receiver/Receiver.h;${CANYON_SOURCE_DIR}/python/bindings/PyReceiver.h;${CANYON_SOURCE_DIR}/python/bindings/PyReceiver.cpp"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_receiver_includes.cmake)
set_tests_properties(receiver_interface_no_ground_truth PROPERTIES LABELS unit)
# ... and on the built libraries: the tracker's libraries do not need the truth side's.
if(BUILD_SHARED_LIBS)
  set(tracker_libs canyon_tracker_common canyon_fmomp canyon_localization canyon_filters
                   canyon_nets canyon_pipeline)
  list(TRANSFORM tracker_libs REPLACE "(.+)" "$<TARGET_FILE:\\1>")
  add_test(NAME tracker_links_no_ground_truth
           COMMAND ${CMAKE_COMMAND} "-DLIBS=${tracker_libs}"
                   -DFORBIDDEN=$<TARGET_FILE_NAME:canyon_channel>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tracker_links.cmake)
  set_tests_properties(tracker_links_no_ground_truth PROPERTIES LABELS unit)
endif()

# The Python module's tests (pytest through ctest; any non-zero exit, 5 = no tests collected
# included, fails).
if(TARGET canyon_cosim_python)
  add_test(NAME python_tests
           COMMAND ${CANYON_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CANYON_SOURCE_DIR}/python/tests)
  set_tests_properties(python_tests PROPERTIES LABELS integration TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;COSIM=$<TARGET_FILE:cosim>;SUMO_HOME=/usr/share/sumo")
endif()

# The package `cmake --install` makes, used by examples/plugin_loop (label integration).
add_subdirectory(install)
