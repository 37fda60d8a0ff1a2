#!/usr/bin/env bash
# Unpacks ../shared/data/bandai-namco-2.tar.zst into build/data (once) for tests and benchmarks.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
archive="$here/../shared/data/bandai-namco-2.tar.zst"
dest="$here/build/data"
if [ ! -f "$archive" ]; then echo "unpack-data: $archive absent; data tests will skip" >&2; exit 0; fi
if [ -d "$dest/Bandai-Namco-Research-Motiondataset-2/data" ]; then exit 0; fi
mkdir -p "$dest"
zstd -q -d --long=27 -c "$archive" | tar -x -C "$dest"
