#!/usr/bin/env bash
# Configures and builds the release preset (x86-64-v3: AVX2 + FMA; warnings are errors). Used by
# main.sh and test.sh. CANYON_PRESET=portable builds for CPUs without AVX2 (x86-64, SSE2) into
# build/portable; configuring the release preset on such a CPU stops and says so.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-$(nproc)}"
# ccache (when installed) shares its cache between clones in other folders.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
PRESET="${CANYON_PRESET:-release}"
cmake --preset "$PRESET" >/dev/null
cmake --build --preset "$PRESET" -j "$JOBS"
