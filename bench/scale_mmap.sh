#!/usr/bin/env bash
# Training on windows larger than the memory the process may use (issue 8).
#   1. Bandai-Namco windows at stride 1 (about 2.2 GB of training windows), written once.
#   2. In RAM, no limit: `mocap train --in-memory` for STEPS steps (the reference speed).
#   3. Memory-mapped, inside a memory cgroup of LIMIT_MB (the default 1024 MB, under half the
#      training file), with the file evicted from the page cache first so that every page the
#      run touches is charged to it: the same training, its speed and the cgroup's peak use.
#   4. --in-memory inside the same cgroup: must fail (the kernel kills it), which shows the
#      limit is real.
# Needs root for the cgroup (v1 memory controller or v2) and python3 for the eviction.
# Environment: BUILD (default build), DATA (unpacked clips), OUT (default /tmp/mocap-scale),
# LIMIT_MB (1024), STEPS (100), STRIDE (1), MODEL (saae: no codebook pass at the end), SIZE
# (more train flags, e.g. "--hidden 32 --code 16": a small model makes the run I/O-bound; with
# STEPS=700 it reads the whole 2.1 GB training file, more than twice the limit, plus a
# validation pass), RUNS (which parts, default "ram mapped warm fail").
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
MOCAP=${MOCAP:-$BUILD/bin/mocap}
DATA=${DATA:-build/data/Bandai-Namco-Research-Motiondataset-2/data}
OUT=${OUT:-/tmp/mocap-scale}
LIMIT_MB=${LIMIT_MB:-1024}
STEPS=${STEPS:-100}
STRIDE=${STRIDE:-1}
MODEL=${MODEL:-saae}
RUNS=" ${RUNS:-ram mapped warm fail} "
[ -x "$MOCAP" ] || { echo "no $MOCAP: build first (scripts/build.sh)" >&2; exit 2; }
scripts/unpack-data.sh
mkdir -p "$OUT"
W=$OUT/windows-stride$STRIDE
if [ ! -f "$W/manifest.json" ]; then
  echo "scale_mmap: writing windows at stride $STRIDE to $W" >&2
  "$MOCAP" windows "$DATA" -o "$W" --layout positions70 --fps 30 --window 60 --stride "$STRIDE" \
    --seed 1 -q
fi
train_bytes=$(stat -c %s "$W/train/windows.npy")
limit=$((LIMIT_MB * 1024 * 1024))
echo "scale_mmap: train/windows.npy $((train_bytes / 1048576)) MB, limit $LIMIT_MB MB" \
  "($(python3 -c "print(f'{$train_bytes / $limit:.2f}')")x)" >&2
(( train_bytes >= 2 * limit )) || echo "scale_mmap: warning: the file is under 2x the limit" >&2

# A memory cgroup of LIMIT_MB (v1 memory controller, else v2).
if [ -d /sys/fs/cgroup/memory ]; then
  CG=/sys/fs/cgroup/memory/mocap-scale-$$
  mkdir "$CG"
  echo "$limit" > "$CG/memory.limit_in_bytes"
  peak() { cat "$CG/memory.max_usage_in_bytes"; }
  reset_peak() { echo 0 > "$CG/memory.max_usage_in_bytes"; }
else
  CG=/sys/fs/cgroup/mocap-scale-$$
  mkdir "$CG"
  echo "$limit" > "$CG/memory.max"
  echo 0 > "$CG/memory.swap.max" 2>/dev/null || true
  peak() { cat "$CG/memory.peak" 2>/dev/null || echo 0; }
  reset_peak() { :; }
fi
trap 'rmdir "$CG" 2>/dev/null || true' EXIT
in_cgroup() { (echo "$BASHPID" > "$CG/cgroup.procs" && exec "$@"); }
evict() {  # drop the windows files from the page cache
  python3 - "$W"/*/windows.npy <<'PY'
import os, sys
for f in sys.argv[1:]:
    fd = os.open(f, os.O_RDONLY); os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED); os.close(fd)
PY
}
train() {  # name, then the command that runs mocap; EXTRA: more train flags
  local name=$1; shift
  rm -rf "$OUT/runs/$name"; mkdir -p "$OUT/runs"
  "$@" train --model "$MODEL" --data "$W" -o "$OUT/runs/$name" --max-steps "$STEPS" --seed 1 \
    --threads 1 --json ${SIZE:-} ${EXTRA:-} > "$OUT/runs/$name.json"
  python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(f\"{j['steps']} steps in {j['seconds']:.1f} s = {j['steps']/j['seconds']:.3f} steps/s\")" "$OUT/runs/$name.json"
}

if [[ $RUNS == *" ram "* ]]; then
echo "== in RAM (--in-memory), no limit" >&2
ram=$(EXTRA=--in-memory train ram /usr/bin/time -f "%M" -o "$OUT/ram.rss" "$MOCAP")
echo "in RAM: $ram, max RSS $(( $(tail -n 1 "$OUT/ram.rss") / 1024 )) MB"
fi

if [[ $RUNS == *" mapped "* ]]; then
echo "== memory-mapped, cgroup limit $LIMIT_MB MB, cache evicted" >&2
evict
reset_peak
mapped=$(train mapped in_cgroup "$MOCAP")
majflt=$(awk '$1 == "total_pgmajfault" || $1 == "pgmajfault" {print $2; exit}' "$CG/memory.stat")
echo "memory-mapped under $LIMIT_MB MB: $mapped, cgroup peak $(( $(peak) / 1048576 )) MB," \
  "$majflt major page faults (pages read from disk)"
fi

if [[ $RUNS == *" warm "* ]]; then
echo "== memory-mapped, no limit, the files read into the page cache first" >&2
cat "$W"/*/windows.npy > /dev/null
warm=$(train warm "$MOCAP")
echo "memory-mapped, no limit, warm cache: $warm"
fi

if [[ $RUNS == *" fail "* ]]; then
echo "== --in-memory inside the same limit (must fail)" >&2
evict
rc=0
in_cgroup "$MOCAP" train --model "$MODEL" --data "$W" -o "$OUT/runs/ram-limited" --max-steps 2 \
  --in-memory -q > /dev/null 2>&1 || rc=$?
rm -rf "$OUT/runs/ram-limited"
verdict="see its messages"
if [ "$rc" = 137 ]; then verdict="killed by the kernel: the data does not fit"; fi
echo "--in-memory under $LIMIT_MB MB: exit $rc ($verdict)"
fi
