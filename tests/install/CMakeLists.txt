# canyon-cosim as an installed library (docs/library.md): `cmake --install` of this build into a
# scratch prefix, the installed tree checked (headers self-consistent, nothing internal or
# build-only in it), then examples/plugin_loop configured, built and run against that prefix
# only, with this build's compiler. Needs the whole build done first (as scripts/test.sh does):
# the install copies what is built, it builds nothing.
set(canyon_install_check_args
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DSOURCE_DIR=${CANYON_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/plugin_loop_check
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE})
# The Python module, when built: run from the prefix by its installed example.
if(TARGET canyon_cosim_python)
  list(APPEND canyon_install_check_args -DPYTHON=${CANYON_PYTHON_EXECUTABLE}
       -DPYTHON_INSTALL_DIR=${CANYON_PYTHON_INSTALL_DIR})
endif()
# A sanitized build's libraries need the sanitizer runtime in the consumer too.
if(CANYON_SANITIZE)
  list(APPEND canyon_install_check_args
       "-DEXTRA_CXX_FLAGS=-fsanitize=address,undefined -fno-omit-frame-pointer")
endif()
if(CMAKE_CXX_COMPILER_LAUNCHER)
  list(APPEND canyon_install_check_args -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
add_test(NAME install_and_run_plugin_loop_example
         COMMAND ${CMAKE_COMMAND} ${canyon_install_check_args}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)
set_tests_properties(install_and_run_plugin_loop_example PROPERTIES LABELS integration
                     TIMEOUT 600)
