#!/usr/bin/env bash
# Data-parallel training on one machine (issue 8): Model2 at the default sizes on Bandai-Namco
# windows, STEPS steps of a global batch of 200, as
#   1 process x 1 thread, 1 process x 2 threads, 2 ranks x 1 thread (c10d/Gloo on 127.0.0.1),
# and the single-process step time at the per-rank batches of 8 and 64 ranks (25 and 3), which
# with the measured all-reduce time feed the throughput model in docs/scaling.md.
# Environment: BUILD (default build), WINDOWS (a windows folder; default: made from the
# archive with the eval recipe), STEPS (40), OUT (default /tmp/mocap-scale-dist).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
MOCAP=${MOCAP:-$BUILD/bin/mocap}
STEPS=${STEPS:-40}
OUT=${OUT:-/tmp/mocap-scale-dist}
DATA=${DATA:-build/data/Bandai-Namco-Research-Motiondataset-2/data}
[ -x "$MOCAP" ] || { echo "no $MOCAP: build first (scripts/build.sh)" >&2; exit 2; }
mkdir -p "$OUT"
W=${WINDOWS:-$OUT/windows}
if [ ! -f "$W/manifest.json" ]; then
  scripts/unpack-data.sh
  "$MOCAP" windows "$DATA" -o "$W" --layout positions70 --fps 30 --window 60 --stride 10 \
    --seed 1 -q
fi
summary() {  # JSON files: steps/s of rank 0, seconds in collectives per step
  python3 - "$@" <<'PY'
import json, sys
j = [json.load(open(f)) for f in sys.argv[1:]]
r = j[0]
t = r['step_seconds']  # time in training steps (not the codebook pass or checkpoint at the end)
line = f"{r['steps'] / t:.3f} steps/s ({t / r['steps'] * 1000:.0f} ms/step"
if r.get('world', 1) > 1:
    line += f", all-reduce and waits {r['comm_seconds'] / r['steps'] * 1000:.1f} ms/step"
    line += ", same weights" if len({x['weights_fnv'] for x in j}) == 1 else ", WEIGHTS DIFFER"
line += f"; {r['parameters']} parameters)"
print(line)
PY
}
run() {  # name, then flags
  local name=$1; shift
  rm -rf "$OUT/$name"
  "$MOCAP" train --model model2 --data "$W" -o "$OUT/$name" --max-steps "$STEPS" --seed 1 \
    --json "$@" > "$OUT/$name.json"
}
run one-thread --threads 1
echo "1 process x 1 thread, batch 200: $(summary "$OUT/one-thread.json")"
run two-threads --threads 2
echo "1 process x 2 threads, batch 200: $(summary "$OUT/two-threads.json")"
port=$(( 20000 + $$ % 30000 ))
rm -rf "$OUT/rank0" "$OUT/rank1"
"$MOCAP" train --distributed --rank 1 --world-size 2 --master-port "$port" --model model2 \
  --data "$W" -o "$OUT/rank1" --max-steps "$STEPS" --seed 1 --threads 1 --json \
  > "$OUT/rank1.json" &
r1=$!
"$MOCAP" train --distributed --rank 0 --world-size 2 --master-port "$port" --model model2 \
  --data "$W" -o "$OUT/rank0" --max-steps "$STEPS" --seed 1 --threads 1 --json \
  > "$OUT/rank0.json"
wait "$r1"
echo "2 ranks x 1 thread, batch 200 (100 a rank): $(summary "$OUT/rank0.json" "$OUT/rank1.json")"
for b in 100 25 3; do
  run "batch$b" --threads 1 --batch "$b"
  echo "1 process x 1 thread, batch $b: $(summary "$OUT/batch$b.json")"
done
