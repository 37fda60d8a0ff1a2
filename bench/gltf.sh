#!/usr/bin/env bash
# glTF export against assimp (`assimp export IN.bvh OUT.gltf`, Debian assimp-utils), same run:
#  1. bench_gltf: in-process export times of a 1,000-frame, 22-joint clip (and its BVH file);
#  2. that same BVH through both command-line exporters, process wall time (median of 10);
#  3. every corpus file and a sample of Bandai-Namco clips through both exporters: total wall
#     time, and the Khronos glTF-Validator findings of each output (tools/validate.mjs).
# Usage: bench/gltf.sh [BUILD_DIR (default build)] [BANDAI_SAMPLE (default 24)]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
sample=${2:-24}
corpus=${MOCAP_SHARED_DATA:-$here/../shared/data}/corpus
bandai=${MOCAP_BANDAI_DIR:-$here/build/data/Bandai-Namco-Research-Motiondataset-2/data}
tool=$build/bin/gltf_export_tool
out=$(mktemp -d /tmp/mocap-bench-gltf.XXXXXX)
command -v assimp >/dev/null || { echo "assimp not found (apt-get install assimp-utils)"; exit 1; }
[ -x "$tool" ] || { echo "$tool missing: cmake --build $build --target gltf_export_tool bench_gltf"; exit 1; }

now() { date +%s%N; }
median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

echo "== 1. in-process export, 1,000 frames x 22 joints ($build/bin/bench_gltf)"
"$build/bin/bench_gltf" --out "$out/clip" --reps 30
bvh=$out/clip/bench22.bvh

echo "== 2. the same BVH through each exporter as a process (median of 10 runs, ms)"
for who in mocap assimp; do
  for i in $(seq 10); do
    t0=$(now)
    if [ $who = mocap ]; then "$tool" "$out/clip/p_mocap.glb" "$bvh"
    else assimp export "$bvh" "$out/clip/p_assimp.gltf" >/dev/null; fi
    echo $(( ($(now) - t0) / 1000 ))
  done | median | awk -v w=$who '{printf "  %-7s %8.2f ms\n", w, $1 / 1000}'
done

echo "== 3. corpus + $sample Bandai clips through both exporters"
mapfile -t files < <(find "$corpus" -name '*.bvh' | sort)
if [ -d "$bandai" ]; then
  mapfile -t all < <(find "$bandai" -name '*.bvh' | sort)
  step=$(( ${#all[@]} / sample )); [ "$step" -ge 1 ] || step=1
  for ((i = 0; i < ${#all[@]} && i / step < sample; i += step)); do files+=("${all[$i]}"); done
fi
mkdir -p "$out/mocap" "$out/assimp"
declare -A ms fails
for who in mocap assimp; do
  fails[$who]=0; t0=$(now)
  for i in "${!files[@]}"; do
    f=${files[$i]}; n=$(printf '%03d' "$i")_$(basename "$f" .bvh)
    if [ $who = mocap ]; then "$tool" "$out/mocap/$n.glb" "$f" 2>/dev/null || fails[$who]=$((fails[$who] + 1))
    else assimp export "$f" "$out/assimp/$n.gltf" >/dev/null 2>&1 || fails[$who]=$((fails[$who] + 1)); fi
  done
  ms[$who]=$(( ($(now) - t0) / 1000000 ))
done
for who in mocap assimp; do
  node "$here/tools/validate.mjs" --json --allow-warnings "$out/$who"/*.gl* > "$out/$who.json" || true
  python3 - "$out/$who.json" "$who" "${#files[@]}" "${fails[$who]}" "${ms[$who]}" <<'PY'
import json, sys, collections
rep = json.load(open(sys.argv[1])); who, n, fails, ms = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
fs = rep["files"]
clean = sum(1 for f in fs if f["errors"] == 0 and f["warnings"] == 0)
codes = collections.Counter()
for f in fs:
    for k, v in f["codes"].items(): codes[k] += 1  # files showing each finding
print(f"  {who:7s} {n} inputs, {fails} export failures, {ms} ms total; validator {rep['validator']}: "
      f"{sum(f['errors'] for f in fs)} errors, {sum(f['warnings'] for f in fs)} warnings, "
      f"{sum(f['infos'] for f in fs)} infos in {len(fs)} files; {clean} files with 0 errors and 0 warnings")
for k, v in codes.most_common(8):
    if not k.startswith("hint"): print(f"          {k}: in {v} files")
PY
done
echo "outputs in $out"
