#!/usr/bin/env bash
# Behaviour check of a refactor: runs the default scenario and the ds1 import with the current
# build and cmp's every record (config.ini, the CSVs, records.h5) against a baseline made the
# same way before the change. A baseline of another build (another commit) has other
# provenance_* root attributes in records.h5: then everything else in it is compared.
#   scripts/cmp_records.sh --make BASELINE_DIR     # before the change
#   scripts/cmp_records.sh BASELINE_DIR            # after it: exit 0 when all identical
set -euo pipefail
cd "$(dirname "$0")/.."
COSIM=${COSIM:-build/release/cosim/cosim}
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
make_runs() {  # DIR
  "$COSIM" run --config scenarios/urban_canyon/default.ini --out "$1/default" > "$1/default.log"
  "$COSIM" import --dir data/authors_raytrace/ds1 --out "$1/ds1" > "$1/ds1.log"
}
if [ "${1:-}" = "--make" ]; then
  [ -n "${2:-}" ] || { echo "usage: $0 --make BASELINE_DIR" >&2; exit 2; }
  mkdir -p "$2" && make_runs "$2" && echo "baseline in $2"
  exit 0
fi
[ -n "${1:-}" ] && [ -d "$1/default" ] && [ -d "$1/ds1" ] ||
  { echo "usage: $0 BASELINE_DIR (made with --make)" >&2; exit 2; }
now=$(mktemp -d)
trap 'rm -rf "$now"' EXIT
make_runs "$now"
# records.h5 of another build differs in its root attributes provenance_* (the commit, build
# type, ...) only: every group, dataset and other attribute must be equal, bit for bit.
PY=${CANYON_PYTHON:-/usr/bin/python3}
same_h5_but_provenance() {  # A B
  "$PY" - "$1" "$2" <<'PYEOF'
import sys, h5py, numpy as np
def walk(f):
    items = {}
    def visit(name, obj):
        items[name] = obj
    f.visititems(visit)
    return items
def attrs(obj, root):
    return {k: obj.attrs[k] for k in obj.attrs if not (root and k.startswith("provenance_"))}
def same(x, y):
    return type(x) == type(y) and np.array_equal(np.asarray(x), np.asarray(y))
with h5py.File(sys.argv[1], "r") as a, h5py.File(sys.argv[2], "r") as b:
    ok = attrs(a, True).keys() == attrs(b, True).keys() and all(
        same(attrs(a, True)[k], attrs(b, True)[k]) for k in attrs(a, True))
    ia, ib = walk(a), walk(b)
    ok = ok and ia.keys() == ib.keys()
    for name in ia if ok else []:
        x, y = ia[name], ib[name]
        if type(x) != type(y) or attrs(x, False).keys() != attrs(y, False).keys() or not all(
                same(attrs(x, False)[k], attrs(y, False)[k]) for k in attrs(x, False)):
            ok = False
        elif isinstance(x, h5py.Dataset) and (x.dtype != y.dtype or x.shape != y.shape or
                                              x[()].tobytes() != y[()].tobytes()):
            ok = False
sys.exit(0 if ok else 1)
PYEOF
}
status=0
h5note=""
for d in default ds1; do
  for f in config.ini ego.csv traffic.csv paths.csv radio.csv tracking.csv records.h5; do
    cmp -s "$1/$d/$f" "$now/$d/$f" && continue
    if [ "$f" = records.h5 ] && same_h5_but_provenance "$1/$d/$f" "$now/$d/$f"; then
      h5note=" (records.h5: identical but for the root attributes provenance_*)"
      continue
    fi
    echo "differs: $d/$f"; status=1
  done
done
[ $status = 0 ] && echo "identical: default run and ds1 import (config.ini, ego/traffic/paths/radio/tracking.csv, records.h5)$h5note"
exit $status
