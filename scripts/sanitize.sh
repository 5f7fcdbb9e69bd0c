#!/usr/bin/env bash
# The sanitized suite: configures and builds the asan preset (AddressSanitizer, LeakSanitizer
# and UBSan, a finding aborts its test) into build/asan and runs every test but the `slow` ones
# (the asan test preset). Leaks inside Debian's libraries (Xerces-C through libsumo, ICU) are
# suppressed by cmake/lsan.supp, each with its reason; anything in our code fails its test.
# About 35 min to build on 2 idle cores, the suite several times the release suite's time.
#   scripts/sanitize.sh [ctest options...]      e.g. scripts/sanitize.sh -R cosim
# JOBS (default: the number of cores) sets the build and test parallelism.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-$(nproc)}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$JOBS"
# The preset's environment sets LSAN_OPTIONS / UBSAN_OPTIONS / ASAN_OPTIONS (CMakePresets.json).
ctest --preset asan --timeout 3600 -j "$JOBS" "$@"
