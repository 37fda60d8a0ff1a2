#!/usr/bin/env bash
# The paper's evaluation reproduced on Bandai-Namco dataset-2 (issue 6), from the archive:
# unpack, windows (--fps 30 --window 60 --stride 10, layout positions70, split seed 1), train
# SVAE, SAAE, Model1, Model2 (style dims 2, 3, 5) and the style and content classifiers, each
# with a wall-time budget of BUDGET minutes, then `mocap eval` into $OUT/eval.
#   BUILD=build-eval bench/eval_bandai.sh                      # the full run: 8 x 15 min
#   BUDGET=0.3 SUBSET=300 BUILD=build-eval bench/eval_bandai.sh  # a smoke run (minutes)
# Environment: BUILD (build folder, default build), BUDGET (minutes per training, default 15),
# SEED (training and evaluation seed, default 1), THREADS (torch threads per training, default
# 1), SUBSET (use only every k-th clip so that about this many clips remain; default all),
# OUT (work folder, default /tmp/mocap-eval-bandai), DATA (the unpacked clips).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
BUDGET=${BUDGET:-15}
SEED=${SEED:-1}
THREADS=${THREADS:-1}
SUBSET=${SUBSET:-0}
OUT=${OUT:-/tmp/mocap-eval-bandai}
DATA=${DATA:-build/data/Bandai-Namco-Research-Motiondataset-2/data}
MOCAP=$BUILD/bin/mocap
[ -x "$MOCAP" ] || { echo "no $MOCAP: build first (scripts/build.sh)" >&2; exit 2; }
scripts/unpack-data.sh
[ -d "$DATA" ] || { echo "no $DATA (archive absent?)" >&2; exit 2; }
mkdir -p "$OUT"
echo "eval_bandai: budget $BUDGET min per training, seed $SEED, threads $THREADS, subset ${SUBSET:-all}" >&2

inputs=("$DATA")
if [ "$SUBSET" -gt 0 ]; then
  # Every k-th clip (with its label file), so that all (content, style) pairs stay present.
  rm -rf "$OUT/clips" && mkdir -p "$OUT/clips"
  total=$(ls "$DATA" | grep -c '\.bvh$')
  k=$(( total / SUBSET )); [ "$k" -ge 1 ] || k=1
  ls "$DATA" | grep '\.bvh$' | awk -v k="$k" 'NR % k == 0' | while read -r f; do
    ln -s "$(realpath "$DATA/$f")" "$OUT/clips/$f"
    j="${f%.bvh}.json"; [ -f "$DATA/$j" ] && ln -s "$(realpath "$DATA/$j")" "$OUT/clips/$j"
  done
  inputs=("$OUT/clips")
fi

rm -rf "$OUT/windows"
"$MOCAP" windows "${inputs[@]}" -o "$OUT/windows" --layout positions70 --fps 30 --window 60 \
  --stride 10 --seed 1 -q

train() {  # name, then train flags
  local name=$1; shift
  rm -rf "$OUT/runs/$name"
  mkdir -p "$OUT/runs"
  echo "eval_bandai: training $name ($BUDGET min)" >&2
  "$MOCAP" train --data "$OUT/windows" -o "$OUT/runs/$name" --time-budget "$BUDGET" \
    --epochs 100000 --seed "$SEED" --threads "$THREADS" --json "$@" > "$OUT/runs/$name.json"
}
train svae --model svae
train saae --model saae
train model1 --model model1
for d in 2 3 5; do train "model2-${d}dim" --model model2 --style-dim "$d"; done
train style-clf --model classifier --target style
train content-clf --model classifier --target content

R=$OUT/runs
"$MOCAP" eval "$R/svae" "$R/saae" "$R/model1" "$R/model2-2dim" "$R/model2-3dim" \
  "$R/model2-5dim" --data "$OUT/windows" --style-classifier "$R/style-clf" \
  --content-classifier "$R/content-clf" --seed "$SEED" -o "$OUT/eval"
echo "eval_bandai: report in $OUT/eval/eval.md" >&2
