# The ns-3 adapter's tests (C++17 like the ns-3 side; adapters/ns3/CMakeLists.txt says why).
add_executable(test_adapters_ns3_unit CanyonPathChannelModel_test.cc)
set_target_properties(test_adapters_ns3_unit PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_link_libraries(test_adapters_ns3_unit PRIVATE canyon_ns3 GTest::gtest_main canyon_warnings)
gtest_discover_tests(test_adapters_ns3_unit PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# At recorded steps of a real run: ns-3's gain at f_c against cosim's own (SUMO, the tracker).
add_executable(test_adapters_ns3_integration CrossCheck_integration_test.cc)
set_target_properties(test_adapters_ns3_integration PROPERTIES CXX_STANDARD 17
                                                              CXX_STANDARD_REQUIRED ON)
target_link_libraries(test_adapters_ns3_integration
                      PRIVATE canyon_ns3 canyon_ns3_cosim GTest::gtest_main canyon_warnings)
target_compile_definitions(test_adapters_ns3_integration PRIVATE
                           CANYON_SOURCE_DIR="${CANYON_SOURCE_DIR}"
                           CANYON_NS3_EXECUTABLE="$<TARGET_FILE:canyon-ns3>")
add_dependencies(test_adapters_ns3_integration canyon-ns3)
gtest_discover_tests(test_adapters_ns3_integration PROPERTIES LABELS integration
                     DISCOVERY_TIMEOUT 60)
