#!/bin/sh
# Evaluates the trained VO-ChAT / VP-ChAT on a dataset's test trajectories and writes
# results/nets-eval/ (eval/steps.csv, eval/summary.json, nets_eval.png, table.md).
#
#   scripts/evaluate_nets.sh [DATA.h5] [VO_MODEL] [VP_MODEL] [OUT_DIR]
#
# Defaults: build/datasets/covered.h5, results/models/vochat.pt, results/models/vpchat.pt,
# results/nets-eval. COSIM selects the executable (default build/release/cosim/cosim);
# OVERWRITE=1 replaces an earlier OUT_DIR/eval (refused otherwise).
set -eu
cd "$(dirname "$0")/.."
COSIM=${COSIM:-build/release/cosim/cosim}
DATA=${1:-build/datasets/covered.h5}
VO=${2:-results/models/vochat.pt}
VP=${3:-results/models/vpchat.pt}
OUT=${4:-results/nets-eval}
mkdir -p "$OUT"
"$COSIM" evaluate-nets --data "$DATA" --vo "$VO" --vp "$VP" --out "$OUT/eval" --threads 1 \
  ${OVERWRITE:+--overwrite}
/usr/bin/python3 scripts/plot_nets_eval.py "$OUT/eval" "$OUT/nets_eval.png" "$OUT/table.md"
