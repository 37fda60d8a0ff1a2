#!/usr/bin/env bash
# End-to-end test of the main job (scripts/demo.sh) on the synthetic samples, with a fixed
# number of training steps: every output exists and parses (BVH re-read by `mocap info`, GLB
# checked by the Khronos validator where it is installed, PNG signature), and for every pair
# the style classifier reads the result as the target style and the content classifier as the
# content clip's own activity.
# Usage: demo_check.sh MOCAP_BINARY OUT_DIR [STEPS]
set -euo pipefail
mocap=$1; out=$2; steps=${3:-800}
here=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$out"
bash "$here/scripts/demo.sh" --mocap "$mocap" --out "$out" --steps "$steps" > "$out.log" 2>&1 || {
  cat "$out.log"; echo "FAIL: demo.sh exited non-zero"; exit 1; }
cat "$out.log"
fail() { echo "FAIL: $*"; exit 1; }
shopt -s nullglob
bvh=("$out"/out/*.bvh); glb=("$out"/out/*.glb); png=("$out"/out/*.png)
((${#bvh[@]} == 3)) || fail "expected 3 transferred BVH files, found ${#bvh[@]}"
((${#glb[@]} == 3)) || fail "expected 3 GLB files, found ${#glb[@]}"
((${#png[@]} == 3)) || fail "expected 3 filmstrips, found ${#png[@]}"
"$mocap" info --quiet "${bvh[@]}" || fail "a transferred BVH does not read back"
for p in "${png[@]}"; do
  [ "$(head -c 8 "$p" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "$p is not a PNG"
done
for g in "${glb[@]}"; do [ "$(head -c 4 "$g")" = "glTF" ] || fail "$g is not a GLB"; done
if [ -f "$here/tools/node_modules/three/build/three.module.min.js" ]; then
  html=("$out"/out/*.html)
  ((${#html[@]} == 3)) || fail "expected 3 view pages, found ${#html[@]}"
  grep -q "look at it: open $out/out/" "$out.log" || fail "the demo does not print a page's path"
fi
if command -v node >/dev/null && [ -d "$here/tools/node_modules/gltf-validator" ]; then
  node "$here/tools/validate.mjs" "${glb[@]}" || fail "glTF validator findings"
else
  echo "note: glTF validator not installed; GLB files checked by signature only"
fi
walk=("$out"/out/synth_walk_sad_*__to__proud.bvh)
((${#walk[@]} == 1)) || fail "no sad walk transferred to proud"
# Every pair must take its target style and keep its activity (issue 14). Until 2026-12-22 one
# pair of three could lose it: the tired run made angry read as a walk, and with the cell term
# the sad walk made proud read as a turn. The walk's decoded feet had sunk 2.4 cm into the floor
# (the model's legs came out shorter than the skeleton's), so every reader of the written file,
# which finds the floor from the feet, saw the whole body lifted; the decode now bends the legs to
# reach the feet the features place (FeatureOptions::reach_feet).
for b in "${bvh[@]}"; do
  name=$(basename "$b" .bvh)                       # synth_walk_sad_003__to__proud
  target=${name##*__to__}
  content=$(echo "${name%%__to__*}" | sed -E 's/^synth_(.*)_[^_]+_[^_]+$/\1/')
  "$mocap" classify "$out/runs/style-clf" "$b" --expect "$target" ||
    fail "the style classifier does not read $name as $target"
  "$mocap" classify "$out/runs/content-clf" "$b" --expect "$content" ||
    fail "the content classifier does not read $name as $content"
done
echo "demo end to end: ok"
