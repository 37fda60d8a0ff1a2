#!/usr/bin/env bash
# mocap windows over all Bandai-Namco dataset-2 clips (issue 3: at most 5 s wall on 2 cores).
# Recipe: --window 60 --stride 10 --fps 30 --layout positions70. Prints the wall time, CPU time
# and frames/s of each stage (read = BVH text to Skeleton + Motion, retarget = onto mocap21,
# features = 70-number frames; CPU seconds summed over threads), for 2 threads and 1, and checks
# that both runs wrote identical bytes.
#   BUILD=build-windows bench/windows.sh            (DATA=..., OUT=... to override)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
DATA=${DATA:-build/data/Bandai-Namco-Research-Motiondataset-2/data}
OUT=${OUT:-$(mktemp -d /tmp/mocap-bench-windows.XXXXXX)}
mkdir -p "$OUT"
MOCAP=$BUILD/bin/mocap
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
[ -x "$MOCAP" ] || { echo "no $MOCAP: build first (scripts/build.sh)" >&2; exit 2; }
[ -d "$DATA" ] || { echo "no $DATA: run scripts/unpack-data.sh" >&2; exit 2; }
echo "data: $DATA ($(ls "$DATA" | grep -c '\.bvh$') clips, $(du -sh "$DATA" | cut -f1)); $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
cat "$DATA"/*.bvh > /dev/null  # warm the page cache: the figure is parsing, not the disk
for t in 2 1; do
  rm -rf "$OUT/t$t"
  start=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$OUT/time$t" \
    "$MOCAP" windows "$DATA" -o "$OUT/t$t" --window 60 --stride 10 --fps 30 -j "$t" --json -q \
    > "$OUT/summary$t.json"
  end=$(date +%s.%N)
  "$PY" - "$OUT/summary$t.json" "$OUT/time$t" "$t" "$start" "$end" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
user, sys_t = map(float, open(sys.argv[2]).read().split()[-2:])
wall = float(sys.argv[5]) - float(sys.argv[4])
sec, fps, fr = s["seconds"], s["frames_per_s"], s["frames"]
w = s["windows"]
print(f"threads {sys.argv[3]}: {wall:.2f} s wall (process), {user + sys_t:.2f} s CPU "
      f"(user {user:.2f}, sys {sys_t:.2f}); build {sec['build_wall']:.2f} s, write {sec['write_wall']:.2f} s")
print(f"  read     {sec['read']:6.2f} CPU s  {fps['read']:>10,.0f} frames/s per core ({fr['source']} frames)")
print(f"  retarget {sec['retarget']:6.2f} CPU s  {fps['retarget']:>10,.0f} frames/s per core")
print(f"  features {sec['features']:6.2f} CPU s  {fps['features']:>10,.0f} frames/s per core")
print(f"  overall  {fr['source'] / wall:>10,.0f} frames/s wall; {s['clips']} clips, windows "
      f"train {w['train']} val {w['val']} test {w['test']}")
PY
done
for f in manifest.json train/windows.npy val/windows.npy test/windows.npy train/labels.npy test/provenance.npy; do
  cmp -s "$OUT/t1/$f" "$OUT/t2/$f" || { echo "DIFFERENT between 1 and 2 threads: $f" >&2; exit 1; }
done
echo "1 and 2 threads wrote identical files; output in $OUT ($(du -sh "$OUT/t2" | cut -f1))"
