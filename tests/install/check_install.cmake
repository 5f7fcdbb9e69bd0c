# cmake -DBUILD_DIR=.. -DSOURCE_DIR=.. -DWORK_DIR=.. -DGENERATOR=.. -DCXX_COMPILER=..
#       [-DCXX_LAUNCHER=..] [-DBUILD_TYPE=..] [-DEXTRA_CXX_FLAGS=..] -P check_install.cmake
# Installs the build BUILD_DIR into WORK_DIR/prefix, checks the installed tree, then builds
# SOURCE_DIR/examples/plugin_loop against that prefix in WORK_DIR/build, runs it and checks what
# it prints (tests/install/CMakeLists.txt).
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_install.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()
set(prefix ${WORK_DIR}/prefix)
set(example_build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

# Runs a command; stops with its output when it fails. The output is left in OUT.
function(run_step what)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out
                  TIMEOUT 240)
  string(TIMESTAMP t1 "%s")
  math(EXPR seconds "${t1} - ${t0}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}) after ${seconds} s:\n${out}\n(The test installs "
                        "what is built: is ${BUILD_DIR} fully built and up to date?)")
  endif()
  message(STATUS "${what}: ok (${seconds} s)")
  set(OUT "${out}" PARENT_SCOPE)
endfunction()

# 1. Install. Copies the built files only: nothing is compiled.
run_step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# 2. The installed tree.
set(problems "")
file(GLOB_RECURSE config_file ${prefix}/*/canyon-cosimConfig.cmake)
if(NOT config_file)
  message(FATAL_ERROR "no canyon-cosimConfig.cmake under ${prefix}")
endif()
get_filename_component(config_dir ${config_file} DIRECTORY)
foreach(f canyon-cosimConfigVersion.cmake canyon-cosimTargets.cmake)
  if(NOT EXISTS ${config_dir}/${f})
    list(APPEND problems "missing ${config_dir}/${f}")
  endif()
endforeach()
set(include_root ${prefix}/include/canyon-cosim)
foreach(f bin/cosim share/canyon-cosim/scenarios/urban_canyon/canyon.poly.xml
          share/canyon-cosim/scenarios/urban_canyon/default.ini
          include/canyon-cosim/channel/raytrace/ImageMethodTracer.h
          include/canyon-cosim/channel/synthesis/MeasurementSynthesizer.h
          include/canyon-cosim/channel/bounds/StepBound.h
          include/canyon-cosim/tracker/fmomp/ChannelTracker.h
          include/canyon-cosim/tracker/nets/ChatNets.h
          include/canyon-cosim/driver_model/LookaheadDriver.h
          include/canyon-cosim/tracker/pipeline/ReceiverPipeline.h)
  if(NOT EXISTS ${prefix}/${f})
    list(APPEND problems "missing ${f}")
  endif()
endforeach()
# Every plotting script the commands may run (ResourcePaths::scriptPath) is installed.
file(GLOB scripts RELATIVE ${SOURCE_DIR}/scripts ${SOURCE_DIR}/scripts/*.py)
foreach(f ${scripts})
  if(NOT EXISTS ${prefix}/share/canyon-cosim/scripts/${f})
    list(APPEND problems "missing share/canyon-cosim/scripts/${f}")
  endif()
endforeach()
foreach(f tracker/nets/ChatModules.h tracker/fmomp/FMompKernels.h cosim)
  if(EXISTS ${include_root}/${f})
    list(APPEND problems "internal ${f} is installed")
  endif()
endforeach()
foreach(lib radio channel bounds tracker_common fmomp localization filters nets pipeline
        driver_model)
  file(GLOB found ${prefix}/*/libcanyon_${lib}.* ${prefix}/*/*/libcanyon_${lib}.*)
  if(NOT found)
    list(APPEND problems "no libcanyon_${lib} installed")
  endif()
endforeach()
# Every installed header's includes resolve inside the installed tree, and none needs a
# dependency the package does not provide (LibTorch, SUMO, Boost, HDF5, GoogleTest).
file(GLOB_RECURSE headers RELATIVE ${include_root} ${include_root}/*.h)
list(LENGTH headers num_headers)
foreach(h ${headers})
  file(STRINGS ${include_root}/${h} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${lines})
    if(line MATCHES "\"([^\"]+)\"" AND NOT EXISTS ${include_root}/${CMAKE_MATCH_1})
      list(APPEND problems "${h}: ${line}: not installed")
    endif()
    if(line MATCHES "<(torch|ATen|c10|libsumo|libtraci|boost|H5|hdf5|gtest|tinyxml2)")
      list(APPEND problems "${h}: ${line}: a private dependency")
    endif()
  endforeach()
endforeach()
# The exported targets carry no build-tree flags or paths (relocatable, no -Werror).
file(GLOB exported ${config_dir}/*.cmake)
foreach(f ${exported})
  file(READ ${f} text)
  foreach(bad "-Werror" "canyon_warnings" "-fsanitize" "${SOURCE_DIR}/" "${BUILD_DIR}/")
    string(FIND "${text}" "${bad}" at)
    if(NOT at EQUAL -1)
      list(APPEND problems "${f} contains '${bad}'")
    endif()
  endforeach()
endforeach()
if(problems)
  list(JOIN problems "\n  " text)
  message(FATAL_ERROR "installed tree ${prefix}:\n  ${text}")
endif()
message(STATUS "installed tree: ok (${num_headers} headers)")

# The installed `cosim` runs from the prefix (its RPATH finds the installed libraries), and
# the full closed loop of the installed default scenario runs with the installed models; the
# installed authors' trajectory imports with the installed default scenario (no --config).
run_step("installed cosim --help" ${prefix}/bin/cosim --help)
set(share ${prefix}/share/canyon-cosim)
foreach(f scripts/report.py scripts/plot_trace.py results/models/vochat.pt
          results/models/vpchat.pt data/authors_raytrace/LICENSE
          data/authors_raytrace/ds1/Info_selected.txt scenarios/urban_canyon/canyon.sumocfg)
  if(NOT EXISTS ${share}/${f})
    message(FATAL_ERROR "not installed: share/canyon-cosim/${f}")
  endif()
endforeach()
run_step("installed cosim run (default scenario)" ${prefix}/bin/cosim run --config
         ${share}/scenarios/urban_canyon/default.ini --out ${WORK_DIR}/run)
file(READ ${WORK_DIR}/run/summary.json summary)
foreach(key "\"vochat\"" "\"vpchat\"" "\"orientation_mode\": \"estimated\"")
  string(FIND "${summary}" "${key}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the installed run's summary.json lacks ${key}:\n${summary}")
  endif()
endforeach()
run_step("installed cosim import (ds1, default scenario)" ${prefix}/bin/cosim import --dir
         ${share}/data/authors_raytrace/ds1 --out ${WORK_DIR}/ds1)
if(NOT EXISTS ${WORK_DIR}/ds1/records.h5)
  message(FATAL_ERROR "the installed import wrote no records.h5")
endif()

# The installed Python module (docs/python.md) from the prefix alone: its example receiver in
# the closed loop with ours beside it, the installed scenarios found by the package.
if(PYTHON)
  run_step("installed Python module (examples/python/compare_receivers.py)" ${CMAKE_COMMAND} -E
           env PYTHONPATH=${prefix}/${PYTHON_INSTALL_DIR} ${PYTHON}
           ${share}/examples/python/compare_receivers.py 0.05 ${WORK_DIR}/python_run)
  if(NOT EXISTS ${WORK_DIR}/python_run/records.h5 OR NOT OUT MATCHES "canyon")
    message(FATAL_ERROR "the installed Python example wrote no records.h5 or no side-by-side "
                        "table:\n${OUT}")
  endif()
endif()

# 3. The example: a fresh build against the prefix only, warnings as errors in its own code.
set(configure ${CMAKE_COMMAND} -G ${GENERATOR} -S ${SOURCE_DIR}/examples/plugin_loop
    -B ${example_build} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
    "-DCMAKE_CXX_FLAGS=-Wall -Wextra -Wpedantic -Werror ${EXTRA_CXX_FLAGS}"
    "-DCMAKE_EXE_LINKER_FLAGS=${EXTRA_CXX_FLAGS}"
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)
if(CXX_LAUNCHER)
  list(APPEND configure -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER})
endif()
run_step("configure examples/plugin_loop" ${configure})
file(STRINGS ${example_build}/CMakeCache.txt found_dir REGEX "^canyon-cosim_DIR:")
if(NOT found_dir STREQUAL "canyon-cosim_DIR:PATH=${config_dir}")
  message(FATAL_ERROR "the example found '${found_dir}', not the package in ${config_dir}")
endif()
run_step("build examples/plugin_loop" ${CMAKE_COMMAND} --build ${example_build} -j 2)
# Its include path: the prefix, and nothing of the source or the build tree.
file(READ ${example_build}/compile_commands.json commands)
string(REGEX MATCHALL "(-I|-isystem )[^ \"]+" include_flags "${commands}")
foreach(flag ${include_flags})
  string(REGEX REPLACE "^(-I|-isystem )" "" dir "${flag}")
  string(FIND "${dir}/" "${prefix}/" in_prefix)
  string(FIND "${dir}/" "${SOURCE_DIR}/" in_source)
  string(FIND "${dir}/" "${BUILD_DIR}/" in_build)
  if(NOT in_prefix EQUAL 0 AND (in_source EQUAL 0 OR in_build EQUAL 0))
    message(FATAL_ERROR "the example compiled with '${flag}': not the installed headers")
  endif()
endforeach()

# 4. Run it: every step printed, and the fixes as good as the tracker is on this stretch.
run_step("run plugin_loop" ${example_build}/plugin_loop)
set(output "${OUT}")
message(STATUS "plugin_loop output:\n${output}")
string(REGEX MATCHALL "\nstep +[0-9]+ " step_lines "\n${output}")
list(LENGTH step_lines num_step_lines)
set(final_regex
    "plugin_loop: steps=([0-9]+) fixes=([0-9]+) median_error_m=([0-9.]+) final_error_m=([0-9.]+)")
if(NOT output MATCHES "${final_regex}")
  message(FATAL_ERROR "plugin_loop printed no final line with finite errors")
endif()
set(steps ${CMAKE_MATCH_1})
set(fixes ${CMAKE_MATCH_2})
set(median_error_m ${CMAKE_MATCH_3})
set(final_error_m ${CMAKE_MATCH_4})
if(NOT steps EQUAL 50 OR NOT num_step_lines EQUAL 50)
  message(FATAL_ERROR "plugin_loop ran ${steps} steps and printed ${num_step_lines}; expected 50")
endif()
if(fixes LESS 40)
  message(FATAL_ERROR "plugin_loop: ${fixes} fixes in 50 steps, expected at least 40")
endif()
if(NOT median_error_m LESS 2.0 OR NOT final_error_m LESS 3.0)
  message(FATAL_ERROR "plugin_loop: median error ${median_error_m} m (limit 2), final error "
                      "${final_error_m} m (limit 3)")
endif()
message(STATUS "plugin_loop: ${fixes}/50 fixes, median error ${median_error_m} m, final error "
               "${final_error_m} m: ok")
