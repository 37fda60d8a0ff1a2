#!/usr/bin/env bash
# The transfer as users meet it, on Bandai-Namco dataset-2 (issue 14): one `mocap train`
# command per model with no flag but its budget (the transfer preset), adain and Model2 side by
# side at the same budget (one core each, at the same time), then `mocap eval` of both with
# whole-clip rows (200 pairs of test clips through TransferClip) over three pairing seeds.
#   bench/transfer_bandai.sh                       # about 80 min on the 2-core machine
#   BUDGET=2 CLF_BUDGET=1 bench/transfer_bandai.sh # a smoke run
# Environment: BUILD (default build), BUDGET (minutes per model, default 60), CLF_BUDGET
# (minutes per classifier, default 10), PAIRS (default 200), SEEDS (default "1 2 3"),
# OUT (default /tmp/mocap-transfer-bandai), DATA (the unpacked clips).
# Tables: python3 bench/transfer_tables.py OUT (docs/RESULTS.md, "Whole clips").
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
BUDGET=${BUDGET:-60}
CLF_BUDGET=${CLF_BUDGET:-10}
PAIRS=${PAIRS:-200}
SEEDS=${SEEDS:-1 2 3}
OUT=${OUT:-/tmp/mocap-transfer-bandai}
DATA=${DATA:-build/data/Bandai-Namco-Research-Motiondataset-2/data}
MOCAP=$BUILD/bin/mocap
[ -x "$MOCAP" ] || { echo "no $MOCAP: build first (scripts/build.sh)" >&2; exit 2; }
scripts/unpack-data.sh
mkdir -p "$OUT/runs"
"$MOCAP" windows "$DATA" -o "$OUT/windows" --layout positions70 --fps 30 --window 60 \
  --stride 10 --seed 1 -q
# The folder the whole-clip rows judge: the same clips and split, plus a window on each clip's
# last frames, so that they judge whole clips as `mocap transfer` writes them (docs/RESULTS.md,
# "A window on each clip's last frames").
"$MOCAP" windows "$DATA" -o "$OUT/windows-whole" --layout positions70 --fps 30 --window 60 \
  --stride 10 --seed 1 --end-window --split-from "$OUT/windows" -q
W=$OUT/windows R=$OUT/runs
echo "transfer_bandai: classifiers, $CLF_BUDGET min each, side by side ($(date +%T))" >&2
for t in style content; do
  rm -rf "$R/clf-$t"
  "$MOCAP" train --model classifier --target "$t" --data "$W" -o "$R/clf-$t" \
    --time-budget "$CLF_BUDGET" --epochs 100000 --patience 0 --threads 1 --json > "$R/clf-$t.json" &
done
wait
echo "transfer_bandai: adain and model2, $BUDGET min each, side by side ($(date +%T))" >&2
for m in adain model2; do
  rm -rf "$R/$m"
  # The one command a user types: the transfer preset is the default. --threads 1 so that the
  # two models share the machine evenly (alone, adain defaults to 2 threads, 1.5x the steps).
  "$MOCAP" train --model "$m" --data "$W" -o "$R/$m" --time-budget "$BUDGET" --threads 1 \
    --json > "$R/$m.json" &
done
wait
for seed in $SEEDS; do
  echo "transfer_bandai: eval, seed $seed ($(date +%T))" >&2
  "$MOCAP" eval "$R/adain" "$R/model2" --data "$OUT/windows-whole" --style-classifier "$R/clf-style" \
    --content-classifier "$R/clf-content" --run-transfer --clip-pairs "$PAIRS" --seed "$seed" \
    --threads 2 -q -o "$OUT/eval-seed$seed"
done
/usr/bin/python3 bench/transfer_tables.py "$OUT"
