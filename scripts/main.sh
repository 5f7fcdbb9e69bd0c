#!/usr/bin/env bash
# The main job: set up, build, and run the default scenario through the closed loop.
#   scripts/main.sh [OUT_DIR] [cosim run options...]
# Without OUT_DIR the run goes to runs/default, replacing the previous run there.
# CANYON_PRESET=portable builds and runs the portable (SSE2) build instead (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  OUT="$1"
  shift
  EXTRA=()
else
  # The default output is the main job's own: a rerun replaces its previous result (only a
  # directory cosim wrote; cosim refuses anything else).
  OUT="runs/default"
  EXTRA=(--overwrite)
fi
./build/"${CANYON_PRESET:-release}"/cosim/cosim run --config scenarios/urban_canyon/default.ini --out "$OUT" \
  "${EXTRA[@]}" "$@"
echo "records and summary: $OUT/ (config.ini, ego.csv, traffic.csv, paths.csv, radio.csv, tracking.csv, records.h5, summary.json)"
