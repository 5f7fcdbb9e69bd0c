# The receiver interface's truth boundary (cosim/receiver/Receiver.h): it and the Python
# receiver adapter (python/bindings/PyReceiver.*) include, of the project's headers, only
# channel/radio/ and tracker/ ones (tracker/ itself includes channel/radio/ only:
# check_tracker_includes.cmake) and the interface itself. So no truth type (channel::Path,
# the scene, the traffic, the ego's pose, cosim's records) is reachable from what a receiver
# gets or returns. FILES: the files to check.
set(bad "")
foreach(f ${FILES})
  if(NOT EXISTS ${f})
    list(APPEND bad "${f}: missing")
    continue()
  endif()
  file(STRINGS ${f} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line ${lines})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*" "\\1" inc "${line}")
    if(inc MATCHES "^channel/radio/" OR inc MATCHES "^tracker/" OR
       inc STREQUAL "cosim/receiver/Receiver.h" OR inc STREQUAL "PyReceiver.h")
      continue()
    endif()
    list(APPEND bad "${f}: ${line}")
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "the receiver interface reaches headers outside channel/radio/ and "
                      "tracker/:\n${bad}")
endif()
