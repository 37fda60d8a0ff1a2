#!/usr/bin/env bash
# BVH reading benchmark: libmocap against the bare fast_float scan (peers/numscan.cpp) and
# assimp's BVH importer (peers/assimp_read.cpp), on the same files in the same run.
#   bench/bvh_read.sh [BUILD_DIR] [FILES...]
# BUILD_DIR (default build) must hold bin/mocap and bin/bench_bvh_read; the peers are compiled
# into BUILD_DIR/bench-peers with g++ -O2. FILES default to the unpacked Bandai-Namco clips.
# Figures: docs/bench-bvh.md.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
shift || true
peers="${MOCAP_PEERS:-$here/../shared/peers}"
if [ "$#" -gt 0 ]; then
  files=("$@")
else
  data="${MOCAP_BANDAI_DIR:-$here/build/data/Bandai-Namco-Research-Motiondataset-2/data}"
  files=("$data"/*.bvh)
fi
[ -e "${files[0]}" ] || { echo "no BVH files (unpack the data: scripts/unpack-data.sh)" >&2; exit 1; }
for b in "$build/bin/mocap" "$build/bin/bench_bvh_read"; do
  [ -x "$b" ] || { echo "missing $b: cmake --build $build --target mocap_cli bench_bvh_read" >&2; exit 1; }
done
out="$build/bench-peers"
mkdir -p "$out"
g++ -O2 -std=c++17 -o "$out/numscan" "$peers/numscan.cpp"
g++ -O2 -std=c++17 -o "$out/assimp_read" "$peers/assimp_read.cpp" -lassimp

echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "== files: ${#files[@]}, $(cat "${files[@]}" | wc -c) bytes (read once: page cache warm)"
echo "== in process, from memory (best of REPS)"
ours=$(REPS="${REPS:-3}" "$build/bin/bench_bvh_read" "${files[@]}")
echo "$ours"
scan=$(REPS=5 "$out/numscan" "${files[@]}")
echo "numscan     $scan"
assimp=$(REPS=1 "$out/assimp_read" "${files[@]}")
echo "assimp      $assimp"
mbs() { sed -n "s/.* \([0-9.]*\) MB\/s.*/\1/p"; }
doc1=$(echo "$ours" | grep '^document *threads 1' | mbs)
doc2=$(echo "$ours" | grep '^document *threads 2' | mbs)
mod1=$(echo "$ours" | grep '^skeleton+motion *threads 1' | mbs)
mod2=$(echo "$ours" | grep '^skeleton+motion *threads 2' | mbs)
s=$(echo "$scan" | mbs)
a=$(echo "$assimp" | mbs)
awk -v d1="$doc1" -v d2="$doc2" -v m1="$mod1" -v m2="$mod2" -v s="$s" -v a="$a" 'BEGIN {
  printf "ratio document/numscan: 1 thread %.2f, 2 threads %.2f (target >= 0.6 on one thread)\n", d1 / s, d2 / s;
  printf "ratio skeleton+motion/numscan: 1 thread %.2f, 2 threads %.2f\n", m1 / s, m2 / s;
  printf "ratio skeleton+motion/assimp: 1 thread %.1fx (target >= 10x)\n", m1 / a }'

echo "== whole process (each one process over all files, page cache warm)"
t() { local s e; s=$(date +%s.%N); "$@" > /dev/null; e=$(date +%s.%N); awk -v s="$s" -v e="$e" 'BEGIN{printf "%.2f", e - s}'; }
t_ours=$(t "$build/bin/mocap" info --quiet "${files[@]}")
t_ours2=$(t "$build/bin/mocap" info --quiet -j 2 "${files[@]}")
t_scan=$(REPS=1 t "$out/numscan" "${files[@]}")
t_assimp=$(REPS=1 t "$out/assimp_read" "${files[@]}")
echo "mocap info --quiet: ${t_ours} s (-j 2: ${t_ours2} s); numscan REPS=1: ${t_scan} s; assimp_read REPS=1: ${t_assimp} s"
awk -v o="$t_ours" -v s="$t_scan" -v a="$t_assimp" 'BEGIN {
  printf "whole process: mocap/numscan time %.2f, assimp/mocap time %.1fx\n", o / s, a / o }'
