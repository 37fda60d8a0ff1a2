#!/usr/bin/env bash
# Start-up as a process: `mocap info` and `mocap convert` of one clip against `assimp info` and
# `assimp export` on the same file, and `mocap --version` against the same main with LibTorch
# loaded (`mocap-style --version`, what every command cost before mocap handed the model
# commands over), in one run, interleaved, REPS times each; prints median and range in ms.
#   bench/startup.sh [BUILD_DIR] [CLIP.bvh]
# Figures: docs/bench-bvh.md ("Start-up").
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
clip="${2:-$here/build/data/Bandai-Namco-Research-Motiondataset-2/data/dataset-2_walk_normal_001.bvh}"
reps="${REPS:-30}"
[ -f "$clip" ] || { echo "no clip $clip (scripts/unpack-data.sh)" >&2; exit 1; }
mocap="$build/bin/mocap"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
names=("mocap --version" "mocap-style --version (LibTorch loaded)" "mocap info" "assimp info"
       "mocap convert to .glb" "assimp export to .glb")
cmds=("$mocap --version"
      "$build/bin/mocap-style --version"
      "$mocap info $clip"
      "assimp info $clip"
      "$mocap convert $clip $tmp/m.glb --quiet"
      "assimp export $clip $tmp/a.glb")
declare -A times
for ((r = 0; r < reps; ++r)); do
  for i in "${!cmds[@]}"; do
    t0=$(date +%s%N)
    ${cmds[$i]} > /dev/null 2>&1
    t1=$(date +%s%N)
    times[$i]+="$(( (t1 - t0) / 1000 )) "
  done
done
echo "== $(nproc) cores, $reps runs each, interleaved; $(basename "$clip")"
printf '%-42s %10s %10s %10s\n' "command" "median ms" "min ms" "max ms"
for i in "${!cmds[@]}"; do
  echo "${times[$i]}" | tr ' ' '\n' | grep . | sort -n | awk -v name="${names[$i]}" '
    { v[NR] = $1 } END { printf "%-42s %10.1f %10.1f %10.1f\n", name, v[int((NR + 1) / 2)] / 1000,
                         v[1] / 1000, v[NR] / 1000 }'
done
