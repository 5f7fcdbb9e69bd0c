# A standalone consumer of an installed canyon-cosim (README.md):
#   cmake -S examples/plugin_loop -B build/plugin_loop -DCMAKE_PREFIX_PATH=<canyon-cosim prefix>
#   cmake --build build/plugin_loop && build/plugin_loop/plugin_loop
cmake_minimum_required(VERSION 3.25)
project(canyon_plugin_loop LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(canyon-cosim 0.1 REQUIRED)

add_executable(plugin_loop main.cpp)
# canyon::channel brings canyon::radio; canyon::tracker the F-MOMP tracker and the WLS.
target_link_libraries(plugin_loop PRIVATE canyon::channel canyon::tracker)
# The installed scenario's buildings are the default scene.
target_compile_definitions(plugin_loop PRIVATE
  PLUGIN_LOOP_DEFAULT_BUILDINGS="${CANYON_COSIM_SCENARIO_DIR}/urban_canyon/canyon.poly.xml")
