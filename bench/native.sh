#!/usr/bin/env bash
# The portable build against a -march=native build (cmake -DMOCAP_NATIVE=ON), in one run,
# interleaved REPS times: adain's training step as the one command trains it (the transfer
# preset, batch 200, --threads 1 and 2), the features of every 4th Bandai clip (bench_features), and
# the metrics' distance kernel (bench_metrics). Figures: docs/scaling.md ("A native build").
#   bench/native.sh PORTABLE_BUILD NATIVE_BUILD WINDOWS_DIR     REPS=2 STEPS=30
# Build the native one beside the usual one, for example:
#   cmake -S . -B build-native -G Ninja -DCMAKE_BUILD_TYPE=Release -DMOCAP_NATIVE=ON \
#     -DMOCAP_BUILD_TESTS=OFF && cmake --build build-native --target mocap_cli bench_features bench_metrics
set -euo pipefail
[ $# -eq 3 ] || { sed -n 2,9p "$0" >&2; exit 2; }
portable=$1 native=$2 windows=$3
reps="${REPS:-2}" steps="${STEPS:-30}"
here="$(cd "$(dirname "$0")/.." && pwd)"
data="${MOCAP_BANDAI_DIR:-$here/build/data/Bandai-Namco-Research-Motiondataset-2/data}"
for b in "$portable" "$native"; do
  [ -x "$b/bin/mocap" ] || { echo "no $b/bin/mocap" >&2; exit 1; }
done
grep -q -- '-march=native' "$native/compile_commands.json" ||
  { echo "$native was not configured with -DMOCAP_NATIVE=ON" >&2; exit 1; }
declare -A build=([portable]=$portable [native]=$native)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Seconds a training step: step_seconds of --json (the steps alone, not start-up or loading).
step() {  # build threads
  "$1/bin/mocap" train --model adain --data "$windows" -o "$tmp/run" --max-steps "$steps" \
    --no-select-transfer --threads "$2" --json -q 2> /dev/null |
    /usr/bin/python3 -c "import json,sys; j=json.load(sys.stdin); print('%.4f' % (j['step_seconds'] / $steps))"
  rm -rf "$tmp/run"
}
declare -A t
for ((r = 0; r < reps; ++r)); do
  for th in 1 2; do
    for which in portable native; do
      t[$which-$th]+="$(step "${build[$which]}" "$th") "
    done
  done
  if [ -x "$portable/bin/bench_features" ] && [ -x "$native/bin/bench_features" ]; then
    for which in portable native; do
      t0=$(date +%s%N)
      "${build[$which]}/bin/bench_features" --threads 1 --every 4 "$data"/*.bvh > /dev/null 2>&1 || true
      t[$which-features]+="$(( ($(date +%s%N) - t0) / 1000000 )) "
    done
  fi
done
best() { echo "$1" | tr ' ' '\n' | grep . | sort -g | head -1; }
echo "== $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), best of $reps"
for th in 1 2; do
  p=$(best "${t[portable-$th]}") n=$(best "${t[native-$th]}")
  awk -v p="$p" -v n="$n" -v th="$th" 'BEGIN { printf "adain step, %d thread(s): portable %.3f s, native %.3f s: native %.2fx faster\n", th, p, n, p / n }'
  echo "   (runs: portable ${t[portable-$th]}; native ${t[native-$th]})"
done
if [ -n "${t[portable-features]:-}" ]; then
  p=$(best "${t[portable-features]}") n=$(best "${t[native-features]}")
  awk -v p="$p" -v n="$n" 'BEGIN { printf "bench_features (every 4th clip, 1 thread: read, retarget, features, decode): portable %d ms, native %d ms: %.2fx\n", p, n, p / n }'
fi
if [ -x "$portable/bin/bench_metrics" ] && [ -x "$native/bin/bench_metrics" ]; then
  echo "-- bench_metrics, portable:"; "$portable/bin/bench_metrics" 2>&1 | tail -n 4
  echo "-- bench_metrics, native:"; "$native/bin/bench_metrics" 2>&1 | tail -n 4
fi
