#!/usr/bin/env bash
# Batch mode (issue 17): all Bandai-Namco clips to .glb in one `mocap convert` call, against
# reading them (`mocap info --quiet`, the same files, one process) and against a shell loop of
# single-file `mocap convert` calls, in one run, interleaved REPS times (the loop once, on a
# LOOP-clip sample scaled to all clips, unless LOOP=all). Also --threads 2 against 1, and a
# byte check that both thread counts wrote the same files.
#   bench/batch.sh [BUILD_DIR]           REPS=3 LOOP=300
# Figures: docs/bench-bvh.md ("Batch").
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
data="${MOCAP_BANDAI_DIR:-$here/build/data/Bandai-Namco-Research-Motiondataset-2/data}"
reps="${REPS:-3}"
loop="${LOOP:-300}"
mocap="$build/bin/mocap"
shopt -s nullglob
files=("$data"/*.bvh)
[ ${#files[@]} -gt 0 ] || { echo "no clips under $data (scripts/unpack-data.sh)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
n=${#files[@]}
[ "$loop" = all ] && loop=$n
now() { date +%s%N; }
declare -A t
run() {  # name, command...
  local name=$1; shift
  local t0; t0=$(now)
  "$@" > /dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }
  t[$name]+="$(( ($(now) - t0) / 1000000 )) "
}
for ((r = 0; r < reps; ++r)); do
  rm -rf "$tmp"/glb1 "$tmp"/glb2
  run info "$mocap" info --quiet "${files[@]}"
  run batch1 "$mocap" convert "${files[@]}" -o "$tmp/glb1/{stem}.glb" --threads 1 -q
  run batch2 "$mocap" convert "${files[@]}" -o "$tmp/glb2/{stem}.glb" --threads 2 -q
done
diff -r "$tmp/glb1" "$tmp/glb2" > /dev/null && same=yes || same=NO
mkdir -p "$tmp/loop"
t0=$(now)
for f in "${files[@]:0:$loop}"; do
  "$mocap" convert "$f" "$tmp/loop/$(basename "${f%.bvh}").glb" -q
done
loop_ms=$(( ($(now) - t0) / 1000000 ))
loop_all=$(( loop_ms * n / loop ))
median() { echo "$1" | tr ' ' '\n' | grep . | sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
mi=$(median "${t[info]}"); m1=$(median "${t[batch1]}"); m2=$(median "${t[batch2]}")
echo "== $(nproc) cores, $n clips, $reps runs each (medians, ms)"
echo "mocap info --quiet (read only)        $mi   (runs: ${t[info]})"
echo "convert -o {stem}.glb --threads 1     $m1   (runs: ${t[batch1]})"
echo "convert -o {stem}.glb --threads 2     $m2   (runs: ${t[batch2]})"
echo "shell loop of single converts         $loop_all (the first $loop clips took $loop_ms ms)"
awk -v i="$mi" -v a="$m1" -v b="$m2" -v l="$loop_all" 'BEGIN {
  printf "batch (1 thread) / reading      %.2fx (target at most 1.5x)\n", a / i
  printf "shell loop / batch (1 thread)   %.1fx (target at least 10x)\n", l / a
  printf "threads 2 vs 1                  %.2fx faster\n", a / b }'
echo "same bytes for 1 and 2 threads: $same"
