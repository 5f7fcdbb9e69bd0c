#!/usr/bin/env bash
# The whole test suite: set up, build, run every CTest test (labels unit, integration, slow).
#   scripts/test.sh [ctest options...]   e.g. scripts/test.sh -LE slow   (skip slow tests)
# CANYON_PRESET=portable tests the portable (SSE2) build instead (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
cd build/"${CANYON_PRESET:-release}"
ctest --output-on-failure --timeout 900 -j "${JOBS:-$(nproc)}" "$@"
