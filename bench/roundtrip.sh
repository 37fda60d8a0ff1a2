#!/usr/bin/env bash
# Round trip BVH -> features -> Motion over the Bandai-Namco clips, both layouts.
# Usage: bench/roundtrip.sh [BUILD_DIR]
# Clips: the test split `mocap windows` makes (labels from the names, seed 1, 60/20/20
# stratified by content and style).
set -euo pipefail
build=${1:-build}
data=${MOCAP_BANDAI_DIR:-build/data/Bandai-Namco-Research-Motiondataset-2/data}
shopt -s nullglob
files=("$data"/*.bvh)
if [ ${#files[@]} -eq 0 ]; then echo "no clips under $data (scripts/unpack-data.sh)"; exit 1; fi
cmake --build "$build" --target bench_features >/dev/null
for layout in positions70 euler70; do
  /usr/bin/time -f "wall %e s" "$build/bin/bench_features" --layout $layout --threads 2 --split test "${files[@]}"
done
