#!/usr/bin/env bash
# The paper's evaluation reproduced on Bandai-Namco dataset-2 (issue 6), from the archive:
# unpack, windows (--fps 30 --window 60 --stride 10, layout positions70, split seed 1), train
# SVAE, SAAE, Model1, Model2 (style dims 2, 3, 5) and the style and content classifiers, each
# with a wall-time budget of BUDGET minutes, then `mocap eval` into $OUT/eval.
#   BUILD=build-eval bench/eval_bandai.sh                      # the full run (about 2 h)
#   BUDGET=0.3 SUBSET=300 BUILD=build-eval bench/eval_bandai.sh  # a smoke run (minutes)
# Besides the paper's six models it trains two Model2-5dim variants with the project's
# improvements (docs/RESULTS.md, "Improving transfer"): +cycle (--w-cycle 1) and +cycle-small
# (--w-cycle 1 --w-style-adv 0.1 --code 16, the demo's settings).
# STEPS=1 adds the fine-tuning chain of RESULTS.md's best transfer (about 2 more hours at
# BUDGET 10; the times scale with BUDGET): cycle-small trained on 20 minutes, then 18 on two
# ranks (--distributed), then --init with --lr 3e-4 and --w-content-cls 1 (25 minutes), then
# --w-content-cls 3 (25 minutes), then --cycle-residual on two ranks (25 minutes). These are
# evaluated with --residual into $OUT/eval-steps; the last one's transfer strength is chosen
# on the validation split (eval-val-S) and reported on the test split (eval-final).
# Environment: BUILD (build folder, default build), BUDGET (minutes per generative model,
# default 10), CLF_BUDGET (minutes per classifier, default 5), MOCAP (binary, default
# $BUILD/bin/mocap),
# SEED (training and evaluation seed, default 1), THREADS (torch threads per training, default
# 1), SUBSET (use only every k-th clip so that about this many clips remain; default all),
# OUT (work folder, default /tmp/mocap-eval-bandai), DATA (the unpacked clips).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
BUDGET=${BUDGET:-10}
CLF_BUDGET=${CLF_BUDGET:-5}
SEED=${SEED:-1}
THREADS=${THREADS:-1}
SUBSET=${SUBSET:-0}
STEPS=${STEPS:-0}
OUT=${OUT:-/tmp/mocap-eval-bandai}
DATA=${DATA:-build/data/Bandai-Namco-Research-Motiondataset-2/data}
MOCAP=${MOCAP:-$BUILD/bin/mocap}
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

train() {  # name, minutes, then train flags
  local name=$1 minutes=$2; shift 2
  rm -rf "$OUT/runs/$name"
  mkdir -p "$OUT/runs"
  echo "eval_bandai: training $name ($minutes min) at $(date +%T)" >&2
  # --preset paper: the paper's settings, and the flags below on top of them (the default
  # preset, transfer, is the project's recipe: bench/transfer_bandai.sh).
  "$MOCAP" train --preset paper --data "$OUT/windows" -o "$OUT/runs/$name" --time-budget "$minutes" \
    --epochs 100000 --seed "$SEED" --threads "$THREADS" --json "$@" > "$OUT/runs/$name.json"
}
train style-clf "$CLF_BUDGET" --model classifier --target style
train content-clf "$CLF_BUDGET" --model classifier --target content
train svae "$BUDGET" --model svae
train saae "$BUDGET" --model saae
train model1 "$BUDGET" --model model1
for d in 2 3 5; do train "model2-${d}dim" "$BUDGET" --model model2 --style-dim "$d"; done
train model2-5dim-cycle "$BUDGET" --model model2 --style-dim 5 --w-cycle 1
train model2-5dim-cycle-small "$BUDGET" --model model2 --style-dim 5 --w-cycle 1 \
  --w-style-adv 0.1 --code 16

R=$OUT/runs
"$MOCAP" eval "$R/svae" "$R/saae" "$R/model1" "$R/model2-2dim" "$R/model2-3dim" \
  "$R/model2-5dim" "$R/model2-5dim-cycle" "$R/model2-5dim-cycle-small" --data "$OUT/windows" --style-classifier "$R/style-clf" \
  --content-classifier "$R/content-clf" --seed "$SEED" -o "$OUT/eval"
echo "eval_bandai: report in $OUT/eval/eval.md" >&2
[ "$STEPS" = 1 ] || exit 0

minutes() { awk -v b="$BUDGET" -v m="$1" 'BEGIN { print b * m / 10 }'; }
small=(--model model2 --style-dim 5 --w-cycle 1 --w-style-adv 0.1 --code 16 --lr 3e-4)
rm -rf "$R/cycle-small-long" && cp -r "$R/model2-5dim-cycle-small" "$R/cycle-small-long"
echo "eval_bandai: steps at $(date +%T)" >&2
"$MOCAP" train --resume "$R/cycle-small-long" --time-budget "$(minutes 20)" --threads "$THREADS" \
  -q --json > "$R/cycle-small-long-1.json"
port=$(( 29500 + RANDOM % 1000 ))
two_ranks() {  # log name, then train flags: the same command on ranks 1 and 0
  local name=$1 pids=() rank p; shift
  port=$(( port + 1 ))
  for rank in 1 0; do
    "$MOCAP" train --preset paper "$@" --threads 1 -q --json --distributed --rank "$rank" --world-size 2 \
      --master-port "$port" > "$R/$name-rank$rank.json" &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p"; done
}
two_ranks cycle-small-long-2 --resume "$R/cycle-small-long" --time-budget "$(minutes 18)"
train ft-ccls "$(minutes 25)" "${small[@]}" --init "$R/cycle-small-long" --w-content-cls 1
train ft-ccls3 "$(minutes 25)" "${small[@]}" --init "$R/ft-ccls" --w-content-cls 3
rm -rf "$R/ft-rcyc"
two_ranks ft-rcyc --data "$OUT/windows" -o "$R/ft-rcyc" --time-budget "$(minutes 25)" \
  --epochs 100000 --seed "$SEED" "${small[@]}" --init "$R/ft-ccls3/checkpoint.pt" \
  --w-content-cls 3 --cycle-residual
clfs=(--data "$OUT/windows" --style-classifier "$R/style-clf" --content-classifier "$R/content-clf"
  --seed "$SEED")
"$MOCAP" eval "$R/cycle-small-long" "$R/ft-ccls" "$R/ft-ccls3" "$R/ft-rcyc" --residual \
  "${clfs[@]}" -o "$OUT/eval-steps"
# The strength of the last model's residual transfer: the one with the largest smaller margin
# over the two targets (style 0.8x, content 0.9x of true windows) on the validation split.
for s in 0.8 0.9 1.0; do
  "$MOCAP" eval "$R/ft-rcyc" --residual --split val --strength "$s" "${clfs[@]}" \
    -o "$OUT/eval-val-$s" -q
done
best=$(python3 - "$OUT" <<'PY'
import json, sys
def margin(s):
    j = json.load(open(f"{sys.argv[1]}/eval-val-{s}/eval.json"))
    m = [m for m in j["models"] if m.get("transfer") == "residual"][0]
    return min(m["style_accuracy_transfer"] / m["style_accuracy_true"] - 0.8,
               m["content_accuracy_transfer"] / m["content_accuracy_true"] - 0.9)
print(max(["0.8", "0.9", "1.0"], key=margin))
PY
)
echo "eval_bandai: strength $best chosen on the validation split" >&2
"$MOCAP" eval "$R/ft-rcyc" --residual --strength "$best" "${clfs[@]}" -o "$OUT/eval-final"
echo "eval_bandai: steps report in $OUT/eval-steps/eval.md, final in $OUT/eval-final/eval.md" >&2
