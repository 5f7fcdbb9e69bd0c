# cmake -DLIBS=a.so;b.so -DFORBIDDEN=libcanyon_channel.so... -P check_tracker_links.cmake
# Fails if one of LIBS needs (ELF DT_NEEDED) the FORBIDDEN library: the tracker's libraries
# link the receiver's side only (channel/CMakeLists.txt).
find_program(READELF readelf REQUIRED)
string(REGEX REPLACE "\\.so.*$" ".so" forbidden "${FORBIDDEN}")
foreach(lib ${LIBS})
  execute_process(COMMAND ${READELF} -d ${lib} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "readelf -d ${lib} failed")
  endif()
  if(out MATCHES "NEEDED[^\n]*\\[${forbidden}")
    message(FATAL_ERROR "${lib} needs ${forbidden}: the tracker links the truth side")
  endif()
  if(NOT out MATCHES "SONAME[^\n]*\\[libcanyon_")
    message(FATAL_ERROR "${lib} is not one of canyon-cosim's shared libraries: is this check "
                        "reading the right libraries?")
  endif()
endforeach()
message(STATUS "${LIBS}: no ${forbidden}")
