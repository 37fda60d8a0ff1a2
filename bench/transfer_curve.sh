#!/usr/bin/env bash
# Whole-clip transfer scores against training minutes for the default recipe (issue 14): the
# one command (`mocap train --data W -o RUN --time-budget M`, nothing else) at each budget M,
# two runs side by side on one core each, each judged as bench/transfer_bandai.sh judges (200
# pairs of whole test clips through TransferClip, three pairing seeds), then the curve as a PNG
# (bench/transfer_curve.py). A budget is a run of its own: the late learning-rate drop and the
# choice of transfer belong to a run's end, so the checkpoints of one long run are not what a
# shorter command gives.
#   W=windows JUDGES=DIR bench/transfer_curve.sh      # budgets 10 20 30 60: about 75 min
# Environment: BUILD (default build), W (positions70 windows, 60 frames, as transfer_bandai.sh
# makes them), JUDGES (a folder with clf-style and clf-content, as transfer_bandai.sh trains
# them), BUDGETS (default "10 20 30 60"), PAIRS (default 200), SEEDS (default "1 2 3"), OUT
# (default /tmp/mocap-transfer-curve), PNG (default OUT/curve.png).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
BUDGETS=${BUDGETS:-10 20 30 60}
PAIRS=${PAIRS:-200}
SEEDS=${SEEDS:-1 2 3}
OUT=${OUT:-/tmp/mocap-transfer-curve}
PNG=${PNG:-$OUT/curve.png}
MOCAP=$BUILD/bin/mocap
[ -x "$MOCAP" ] || { echo "no $MOCAP: build first (scripts/build.sh)" >&2; exit 2; }
[ -n "${W:-}" ] && [ -f "$W/manifest.json" ] || { echo "W: a windows folder (see above)" >&2; exit 2; }
[ -n "${JUDGES:-}" ] && [ -d "$JUDGES/clf-style" ] && [ -d "$JUDGES/clf-content" ] ||
  { echo "JUDGES: a folder with clf-style and clf-content" >&2; exit 2; }
mkdir -p "$OUT"
train() {  # minutes
  rm -rf "$OUT/m$1"
  "$MOCAP" train --data "$W" -o "$OUT/m$1" --time-budget "$1" --threads 1 -q
  for s in $SEEDS; do
    "$MOCAP" eval "$OUT/m$1" --data "$W" --style-classifier "$JUDGES/clf-style" \
      --content-classifier "$JUDGES/clf-content" --run-transfer --clip-pairs "$PAIRS" \
      --seed "$s" --threads 1 -q -o "$OUT/e$1/eval-seed$s" > "$OUT/e$1-seed$s.log" 2>&1
  done
  echo "transfer_curve: $1 min done ($(date +%T))" >&2
}
# Two lanes, one core each: the longest budget first, each to the lane with less time so far
# (10 20 30 60: 60 on one lane, 30 + 20 + 10 on the other, an hour in all).
lane_a=() lane_b=() ta=0 tb=0
for m in $(printf '%s\n' $BUDGETS | sort -rn); do
  if ((ta <= tb)); then lane_a+=("$m"); ta=$((ta + m)); else lane_b+=("$m"); tb=$((tb + m)); fi
done
(for m in "${lane_a[@]}"; do train "$m"; done) &
(for m in "${lane_b[@]}"; do train "$m"; done) &
wait
specs=()
for m in $BUDGETS; do specs+=("$m:$OUT/e$m:m$m"); done
/usr/bin/python3 bench/transfer_curve.py "$PNG" "${specs[@]}"
