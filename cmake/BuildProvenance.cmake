# Script mode (cmake -P), run at every build by the canyon_build_provenance target: writes
# OUTPUT (a header of the build's facts) from BuildProvenance.h.in, rewriting it only when a fact
# changed, so a build of an unchanged tree recompiles nothing. The source state comes from git
# at build time: `git describe --always --dirty` says -dirty for uncommitted changes of tracked
# files. A tree without git (a tarball) or without a repository says "unknown".
#   -DSOURCE_DIR=... -DOUTPUT=... -DTEMPLATE=... -DVERSION=... -DBUILD_TYPE=... -DCOMPILER=...
#   -DFLAGS=...
set(CANYON_GIT_DESCRIBE "unknown")
set(CANYON_GIT_COMMIT "unknown")
set(CANYON_GIT_DIRTY "unknown")
find_program(GIT_EXECUTABLE git)
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} describe --always --dirty
                  RESULT_VARIABLE rc OUTPUT_VARIABLE describe ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${SOURCE_DIR} rev-parse HEAD
                  RESULT_VARIABLE rc2 OUTPUT_VARIABLE commit ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND rc2 EQUAL 0 AND describe AND commit)
    set(CANYON_GIT_DESCRIBE "${describe}")
    set(CANYON_GIT_COMMIT "${commit}")
    if(describe MATCHES "-dirty$")
      set(CANYON_GIT_DIRTY "yes")
    else()
      set(CANYON_GIT_DIRTY "no")
    endif()
  endif()
endif()
set(CANYON_VERSION "${VERSION}")
set(CANYON_BUILD_TYPE "${BUILD_TYPE}")
set(CANYON_COMPILER "${COMPILER}")
string(STRIP "${FLAGS}" CANYON_FLAGS)
string(REPLACE "\"" "\\\"" CANYON_FLAGS "${CANYON_FLAGS}")
configure_file(${TEMPLATE} ${OUTPUT} @ONLY)
