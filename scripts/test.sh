#!/usr/bin/env bash
# The project's test command (README, .ci/run): installs what is missing, builds, runs every
# test (unit, real-data, CLI, oracles that are installed), then the ASan+UBSan build's tests.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bash scripts/deps.sh
bash scripts/build.sh
bash scripts/unpack-data.sh
jobs=$(nproc)
echo "== tests (Release) =="
ctest --test-dir build --output-on-failure -j "$jobs" --timeout 600
echo "== tests (ASan + UBSan, libmocap and CLI without torch) =="
gen=(); command -v ninja >/dev/null && gen=(-G Ninja)
[ -f build-asan/CMakeCache.txt ] && gen=()
cmake -S . -B build-asan "${gen[@]}" -DCMAKE_BUILD_TYPE=Debug -DMOCAP_SANITIZE=ON \
  -DMOCAP_WITH_TORCH=OFF -DMOCAP_BANDAI_DIR="$here/build/data/Bandai-Namco-Research-Motiondataset-2/data" >/dev/null
cmake --build build-asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" --timeout 900 -LE 'oracle|slow'
