# canyon_module_library(<target> SOURCES_GLOB <glob...> [HEADERS_GLOB <glob...>]
#                       [INTERNAL_HEADERS <file...>] [NO_INSTALL]
#                       PUBLIC <deps...> PRIVATE <deps...>)
# One library per module folder, its sources found by glob, and its namespaced alias
# canyon::<name> (<name>: the target without its `canyon_` prefix), the name the installed
# package exports too, so in-tree and installed users link the same names (docs/library.md).
#
# HEADERS_GLOB: the module's public headers, a HEADERS file set based at the repository root,
# installed to include/canyon-cosim/ with their repository paths (`#include
# "channel/radio/Ura.h"` works in the build and the install tree alike). INTERNAL_HEADERS (full
# paths) are left out of it and not installed: headers that include LibTorch and the like.
#
# The library is built as BUILD_SHARED_LIBS says (shared by default), installed and exported
# (export set canyon-cosimTargets) unless NO_INSTALL: a NO_INSTALL library is the application's
# own code, always STATIC (and position-independent), linked into the `cosim` executable and
# the Python module. A module with no sources yet is
# an INTERFACE target, so dependants can link it before it is written.
#
# canyon_warnings (and with it -Werror) is linked as $<BUILD_INTERFACE:...>: it never reaches
# the installed interface.
include(GNUInstallDirs)

set(CANYON_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/canyon-cosim)
set(CANYON_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/canyon-cosim)
set(CANYON_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/canyon-cosim)

function(canyon_module_library target)
  cmake_parse_arguments(ARG "NO_INSTALL" ""
                        "SOURCES_GLOB;HEADERS_GLOB;INTERNAL_HEADERS;PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${ARG_SOURCES_GLOB})
  set(headers "")
  if(ARG_HEADERS_GLOB)
    file(GLOB headers CONFIGURE_DEPENDS ${ARG_HEADERS_GLOB})
  endif()
  if(headers AND ARG_INTERNAL_HEADERS)
    list(REMOVE_ITEM headers ${ARG_INTERNAL_HEADERS})
  endif()
  string(REGEX REPLACE "^canyon_" "" name ${target})

  if(sources)
    if(ARG_NO_INSTALL)
      add_library(${target} STATIC ${sources})
      # Position-independent: the Python module (python/, a shared object) links it too.
      set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    else()
      add_library(${target} ${sources})
    endif()
    set(scope PUBLIC)
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC}
                          PRIVATE ${ARG_PRIVATE} $<BUILD_INTERFACE:canyon_warnings>)
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "SHARED_LIBRARY")
      # GCC assumes any exported function of a -fPIC object may be interposed and then neither
      # inlines nor clones it inside its own translation unit; Clang does not. Nobody
      # interposes these libraries, so keep the static build's code generation.
      target_compile_options(${target} PRIVATE
                             $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
      # Each library calls its own copies of the header templates (Eigen's kernels among them):
      # without this the dynamic linker binds every weak template symbol to the first copy in
      # the process's lookup order, which differs between `cosim`, the Python module and the
      # test binaries. The copies differ in code (OpenMP on or off changes Eigen's product
      # blocking), so the same inputs rounded differently per executable.
      target_link_options(${target} PRIVATE LINKER:-Bsymbolic-functions)
      # Every symbol resolves in the declared dependencies: a library that uses what it does
      # not link (the tracker calling the truth side) fails to link.
      if(NOT CANYON_SANITIZE)
        target_link_options(${target} PRIVATE LINKER:--no-undefined)
      endif()
      # Installed next to each other in lib/: find the sibling libraries there, and
      # dependencies outside the system directories (a LibTorch in /opt) where they were linked.
      set_target_properties(${target} PROPERTIES
        VERSION ${PROJECT_VERSION}
        SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
        INSTALL_RPATH "$ORIGIN"
        INSTALL_RPATH_USE_LINK_PATH TRUE)
    endif()
  else()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
    target_link_libraries(${target} INTERFACE ${ARG_PUBLIC})
  endif()
  target_include_directories(${target} ${scope} $<BUILD_INTERFACE:${CANYON_SOURCE_DIR}>)
  target_compile_features(${target} ${scope} cxx_std_20)  # the headers are C++20
  # Installed consumers compile the headers for the library's instruction set: Eigen's packet
  # width and the alignment of fixed-size members follow it (cmake/CanyonIsa.cmake).
  if(CANYON_ISA_FLAG)
    target_compile_options(${target} ${scope} $<INSTALL_INTERFACE:${CANYON_ISA_FLAG}>)
  endif()
  if(headers)
    target_sources(${target} ${scope} FILE_SET HEADERS BASE_DIRS ${CANYON_SOURCE_DIR}
                   FILES ${headers})
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(canyon::${name} ALIAS ${target})

  if(NOT ARG_NO_INSTALL)
    set(header_rule "")
    if(headers)
      set(header_rule FILE_SET HEADERS DESTINATION ${CANYON_INSTALL_INCLUDEDIR})
    endif()
    install(TARGETS ${target} EXPORT canyon-cosimTargets
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
            ${header_rule})
  endif()
endfunction()
