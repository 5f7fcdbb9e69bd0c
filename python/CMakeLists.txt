# The Python module canyon_cosim (docs/python.md): the pybind11 extension _core and the pure-Python
# package around it, assembled in the build tree under python/canyon_cosim/ (PYTHONPATH=
# build/release/python) and installed where the Debian python3 finds it for PREFIX /usr/local
# (PREFIX/lib/python3.X/dist-packages; other prefixes: PYTHONPATH, README).
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(canyon_py_dir ${CMAKE_BINARY_DIR}/python/canyon_cosim)
pybind11_add_module(canyon_cosim_core MODULE NO_EXTRAS bindings/Module.cpp bindings/PyReceiver.cpp)
target_link_libraries(canyon_cosim_core PRIVATE canyon_cosim canyon_warnings)
set_target_properties(canyon_cosim_core PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${canyon_py_dir})

file(GLOB canyon_py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/canyon_cosim/*.py)
set(canyon_py_copies "")
foreach(f ${canyon_py_sources})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${canyon_py_dir}/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f}
                     ${canyon_py_dir}/${n} DEPENDS ${f})
  list(APPEND canyon_py_copies ${canyon_py_dir}/${n})
endforeach()
add_custom_target(canyon_cosim_python ALL DEPENDS ${canyon_py_copies} canyon_cosim_core)

# PREFIX/lib/python3.X/dist-packages/canyon_cosim; the libraries are in PREFIX/lib.
set(CANYON_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages
    CACHE STRING "Where `cmake --install` puts the canyon_cosim package, relative to the prefix")
file(RELATIVE_PATH canyon_py_to_lib ${CMAKE_INSTALL_PREFIX}/${CANYON_PYTHON_INSTALL_DIR}/canyon_cosim
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set_target_properties(canyon_cosim_core PROPERTIES INSTALL_RPATH "$ORIGIN/${canyon_py_to_lib}"
                                                   INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS canyon_cosim_core LIBRARY DESTINATION ${CANYON_PYTHON_INSTALL_DIR}/canyon_cosim)
install(FILES ${canyon_py_sources} DESTINATION ${CANYON_PYTHON_INSTALL_DIR}/canyon_cosim)
install(DIRECTORY ${CANYON_SOURCE_DIR}/examples/python/ DESTINATION ${CANYON_INSTALL_DATADIR}/examples/python)
set(CANYON_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
