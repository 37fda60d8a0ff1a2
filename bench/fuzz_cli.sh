#!/usr/bin/env bash
# The CLI mutation fuzzer's long run (issue 16): MUTANTS mutants (default 5000) of real BVH files
# from many exporters through every command that reads BVH and writes BVH, glTF, .npy or PNG
# (fuzz/mutate_cli.py). Report: OUT/report.json, counts in docs/robustness.md.
#   bench/fuzz_cli.sh                 # about 10 minutes on the 2-core machine
#   MUTANTS=500 bench/fuzz_cli.sh     # a quick look
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
MUTANTS=${MUTANTS:-5000}
SEED=${SEED:-1}
OUT=${OUT:-/tmp/mocap-fuzz-cli}
C=${CORPUS:-../shared/data/corpus}
B=${BANDAI:-build/data/Bandai-Namco-Research-Motiondataset-2/data}
[ -x "$BUILD/bin/mocap" ] || { echo "no $BUILD/bin/mocap: build first" >&2; exit 2; }
[ -d "$C" ] || { echo "no corpus at $C" >&2; exit 2; }
mkdir -p "$OUT"
# One file of each exporter family (the smallest), plus a Bandai clip when unpacked.
seeds=()
for d in "$C"/*/; do
  f=$(ls -S "$d"*.bvh 2>/dev/null | tail -1 || true)
  [ -n "$f" ] && seeds+=("$f")
done
[ -f "$B/dataset-2_walk_normal_001.bvh" ] && seeds+=("$B/dataset-2_walk_normal_001.bvh")
/usr/bin/python3 fuzz/mutate_cli.py --mocap "$BUILD/bin/mocap" --mutants "$MUTANTS" --seed "$SEED" \
  --max-seed-bytes 60000 --keep "$OUT/failed" --json "$OUT/report.json" "${seeds[@]}"
