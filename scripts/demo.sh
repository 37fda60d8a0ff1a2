#!/usr/bin/env bash
# The main job, end to end (README's first command): installs what is missing, builds, then
#   synthesize labelled sample motion (or take --data DIR, your own BVH folder)
#   -> 70-number feature windows -> train style and content classifiers and a small adain model
#   -> transfer a sad walk into a proud one (and two more pairs) -> BVH + GLB
#   -> PNG filmstrips (content | style | result) -> the style and content classifiers' verdicts.
# Usage: scripts/demo.sh [--data DIR] [--out DIR] [--minutes M | --steps N] [--no-build] [--mocap BIN]
#   --minutes: training budget of the model (default 1.5; each classifier gets a third of it).
#   --steps: train the model for exactly N steps instead (each classifier N/3): same result on
#            any machine, for tests.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
data=""; out="$here/build/demo"; minutes=1.5; build=1; steps=0; mocap=""
while (($#)); do
  case "$1" in
    --data) data=$(cd "$2" && pwd); shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --minutes) minutes="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    --mocap) mocap="$2"; build=0; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "demo: unknown option $1 (try --help)" >&2; exit 2 ;;
  esac
done
cd "$here"
if ((build)); then
  bash scripts/deps.sh
  bash scripts/build.sh
fi
[ -n "$mocap" ] || mocap="$here/build/bin/mocap"
[ -x "$mocap" ] || { echo "demo: $mocap is missing; run without --no-build" >&2; exit 1; }
start=$(date +%s)
rm -rf "$out"; mkdir -p "$out/out"
step() { printf '\n== %s (%ds)\n' "$1" $(( $(date +%s) - start )); }

if [ -z "$data" ]; then
  step "synthesize sample motion (walk, run, wave, turn x proud, sad, tired, angry)"
  "$mocap" synth -o "$out/samples" --seed 1
  data="$out/samples"
  window=30; stride=5
else
  window=60; stride=10
fi

step "feature windows (positions70, ${window} frames, stride ${stride}, 30 fps)"
"$mocap" windows "$data" -o "$out/windows" --window "$window" --stride "$stride" --fps 30 --seed 1

if ((steps > 0)); then
  # A fixed step count on one thread: the same weights on any machine.
  clf_limit=(--max-steps $((steps / 3))); m2_limit=(--max-steps "$steps"); what="$steps steps"
  threads=1
else
  clf_limit=(--time-budget "$(awk -v m="$minutes" 'BEGIN { printf "%.2f", m / 3 }')")
  m2_limit=(--time-budget "$minutes"); what="$minutes min"
  threads=2  # adain trains 1.5x faster on both cores (docs/scaling.md)
fi
step "train the style classifier"
"$mocap" train --model classifier --target style --data "$out/windows" -o "$out/runs/style-clf" \
  --batch 64 --epochs 40 "${clf_limit[@]}" --seed 1 --threads 1 --quiet
step "train the content classifier"
"$mocap" train --model classifier --target content --data "$out/windows" -o "$out/runs/content-clf" \
  --batch 64 --epochs 40 "${clf_limit[@]}" --seed 1 --threads 1 --quiet
step "train adain, the transfer model ($what)"
# The transfer preset (the default): it also chooses the run's transfer mode and strength on the
# validation split, which `mocap transfer` then uses.
# Instance norm on the content code: on these small synthetic samples in a few hundred steps
# it keeps the activities the preset's mean-only norm loses (the sad walk made proud runs);
# on Bandai-Namco in an hour the preset's is better (docs/RESULTS.md).
"$mocap" train --model adain --data "$out/windows" -o "$out/runs/adain" \
  --batch 32 --lr 0.003 --hidden 64 --patience 0 --content-norm instance \
  --epochs 1000 "${m2_limit[@]}" --seed 1 --threads "$threads" --quiet

# Pairs: (content clip, style clip, target style) from the test split of the windows folder.
pairs=$(python3 - "$out/windows/manifest.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
names = m["labels"]["style"]
test = [c for c in m["clips"] if c["split"] == "test"] or m["clips"]
def first(content, style):
    for c in test:
        if (content is None or c["content"] == content) and names[c["style"]] == style:
            return c
    return None
contents = m["labels"]["content"]
# (preferred content, source style, target style): a sad walk made proud, and two more.
wanted = [("walk", "sad", "proud"), ("run", "tired", "angry"), ("wave", "proud", "sad")]
done = 0
for want, src, dst in wanted:
    cands = sorted((c for c in test if names[c["style"]] == src),
                   key=lambda c: contents[c["content"]] != want)
    for c in cands:
        s = first(c["content"], dst)
        if s:
            print(c["file"], s["file"], dst)
            done += 1
            break
if done == 0:  # a user's data without these style names: any two styles of one content
    for c in test:
        s = next((d for d in test if d["content"] == c["content"] and d["style"] != c["style"]), None)
        if s:
            print(c["file"], s["file"], names[s["style"]])
            break
PY
)
[ -n "$pairs" ] || { echo "demo: no content/style pair found in the test split" >&2; exit 1; }

step "transfer, export, render and a page to play them"
# The pages inline three.js from tools/ (scripts/deps.sh installs it with npm); without it the
# demo still writes everything else.
view=(); pages=0
if [ -f "$here/tools/node_modules/three/build/three.module.min.js" ]; then view=(1); fi
verdicts=()
while read -r content style target; do
  [ -n "$content" ] || continue
  cpath=$(find "$data" -name "$content" -print -quit); spath=$(find "$data" -name "$style" -print -quit)
  name="${content%.bvh}__to__${target}"
  page=()
  if ((${#view[@]})); then page=(--view "$out/out/$name.html"); pages=$((pages + 1)); fi
  "$mocap" transfer "$out/runs/adain" --content "$cpath" --style "$spath" -o "$out/out/$name.bvh" \
    "${page[@]}" --quiet
  "$mocap" convert "$out/out/$name.bvh" "$out/out/$name.glb" --quiet
  "$mocap" render "$cpath" "$spath" "$out/out/$name.bvh" -o "$out/out/$name.png" --figures 6 \
    --label content --label "style ($target)" --label result --quiet
  verdict=$("$mocap" classify "$out/runs/style-clf" "$out/out/$name.bvh" | sed 's/^[^:]*: //')
  kept=$("$mocap" classify "$out/runs/content-clf" "$out/out/$name.bvh" | sed 's/^[^:]*: //')
  verdicts+=("$name.bvh  target $target"$'\n'"      style:   $verdict"$'\n'"      content: $kept")
done <<< "$pairs"

step "done"
echo "the classifiers' verdicts on the transferred clips (style should be the target, content kept):"
for v in "${verdicts[@]}"; do echo "  $v"; done
cat <<EOF_OUT

outputs (in $out):
  samples/ or your data   input BVH clips
  windows/                feature windows (.npy + manifest.json; numpy.load reads them)
  runs/adain/             the transfer model: checkpoint, log.csv, loss.png
  runs/style-clf/         style classifier checkpoint, log.csv, loss.png
  runs/content-clf/       content classifier (does the result still walk, run, wave?)
  out/*.bvh, out/*.glb    transferred motion as BVH and glTF (open the .glb in any viewer)
  out/*.png               filmstrips: content | style | result
EOF_OUT
if ((pages)); then
  first=$(ls "$out"/out/*.html | head -1)
  echo "  out/*.html              pages that play content | style | result side by side in a browser"
  echo
  echo "look at it: open $first"
else
  echo "  (no out/*.html pages: three.js is not installed in tools/; run scripts/deps.sh)"
fi
