#!/usr/bin/env bash
# Filmstrips of style transfer on Bandai-Namco test clips (issue 6): for every style, PAIRS
# pairs of (content clip of another style and activity, style clip of that style), the
# transfer by RUN, and one PNG per pair with three rows: content, style, result. Also asks the
# style and content classifiers about each result.
# Usage: bench/filmstrips.sh RUN_DIR WINDOWS_DIR OUT_DIR [STYLE_CLF CONTENT_CLF]
# Environment: BUILD (default build), MOCAP, DATA (unpacked clips), PAIRS (2), SEED (1),
# RESIDUAL (1: Model2's residual transfer, `mocap transfer --residual`; default 0), STRENGTH
# (`mocap transfer --strength`, default 1).
set -euo pipefail
cd "$(dirname "$0")/.."
run=$1; windows=$2; out=$3; sclf=${4:-}; cclf=${5:-}
BUILD=${BUILD:-build}
MOCAP=${MOCAP:-$BUILD/bin/mocap}
DATA=${DATA:-build/data/Bandai-Namco-Research-Motiondataset-2/data}
PAIRS=${PAIRS:-2}
SEED=${SEED:-1}
extra=(--strength "${STRENGTH:-1}")
[ "${RESIDUAL:-0}" = 1 ] && extra+=(--residual)
mkdir -p "$out"
# Pairs from the test split's clips of at least 90 frames: content and style clips differ in
# both style and activity, so the result must take one from each.
python3 - "$windows/manifest.json" "$PAIRS" "$SEED" > "$out/pairs.txt" <<'PY'
import json, random, sys
m = json.load(open(sys.argv[1])); pairs = int(sys.argv[2]); rng = random.Random(int(sys.argv[3]))
styles, contents = m["labels"]["style"], m["labels"]["content"]
test = [c for c in m["clips"] if c.get("split") == "test" and c.get("frames", 0) >= 90]
for s, name in enumerate(styles):
    for _ in range(pairs):
        st = rng.choice([c for c in test if c["style"] == s])
        ct = rng.choice([c for c in test if c["style"] != s and c["content"] != st["content"]])
        print(ct["file"], st["file"], name, contents[ct["content"]], styles[ct["style"]],
              contents[st["content"]])
PY
while read -r cf sf style cname cstyle sname; do
  base="${cf%.bvh}__to__${style}"
  # Model2 takes the style clip; Model1 only a style name.
  "$MOCAP" transfer "$run" --content "$DATA/$cf" --style "$DATA/$sf" -o "$out/$base.bvh" -q \
    "${extra[@]}" \
    2>/dev/null || "$MOCAP" transfer "$run" --content "$DATA/$cf" --style "$style" \
    -o "$out/$base.bvh" -q
  "$MOCAP" render "$DATA/$cf" "$DATA/$sf" "$out/$base.bvh" -o "$out/$base.png" --figures 8 \
    --label "content: $cname ($cstyle)" --label "style: $style ($sname)" \
    --label "result: $cname made $style" -q
  label() { "$MOCAP" classify "$1" "$2" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)[0]["label"])'; }
  verdict=""
  [ -z "$sclf" ] || verdict="style $(label "$sclf" "$out/$base.bvh")"
  [ -z "$cclf" ] || verdict="$verdict, content $(label "$cclf" "$out/$base.bvh")"
  echo "$base: $cname ($cstyle) + $style ($sname) -> $verdict"
done < "$out/pairs.txt"
