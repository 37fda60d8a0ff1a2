#!/usr/bin/env bash
# Installs the Debian 12 packages the project builds and tests with, only those missing.
# Usage: scripts/deps.sh
set -euo pipefail
pkgs=(build-essential cmake ninja-build pkg-config zstd python3 python3-numpy
      libeigen3-dev libtinygltf-dev libcli11-dev libgtest-dev nlohmann-json3-dev
      # FBX, glTF and COLLADA input (mocap/scene.h)
      libassimp-dev
      libfast-float-dev libstb-dev libtorch-dev
      # the Python module (import mocap) for Debian's /usr/bin/python3
      python3-dev pybind11-dev
      # gloo headers: torch's c10d ProcessGroupGloo.hpp includes them (mocap train --distributed)
      libgloo-dev
      # sanitizer and fuzzing runtimes for the ASan/UBSan build and the fuzz target
      clang-14 libclang-rt-14-dev
      # peers the benchmarks and oracle tests compare against
      libassimp-dev assimp-utils python3-torch
      # headless browser for the glTF viewer check (three.js in Chromium)
      chromium
      # Blender 3.4, the oracle that reads our BVH and writes the FBX and COLLADA files the
      # scene reader is checked against (tests labelled oracle; they skip without it)
      blender)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm run the glTF validator and viewer check. Any node of version 18 or later will
# do: a machine may already have one from elsewhere (whose npm conflicts with Debian's package),
# so ask Debian only when the commands are absent.
command -v node >/dev/null || missing+=(nodejs)
command -v npm >/dev/null || missing+=(npm)
if ((${#missing[@]})); then
  echo "deps: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
# The glTF oracles from npm (Khronos gltf-validator, three, playwright-core; tools/package.json)
# for the export tests; skipped quietly when npm is absent.
here=$(cd "$(dirname "$0")/.." && pwd)
npm_missing=0
for m in gltf-validator three playwright-core; do
  [ -d "$here/tools/node_modules/$m" ] || npm_missing=1
done
if command -v npm >/dev/null && [ "$npm_missing" = 1 ] && [ -f "$here/tools/package.json" ]; then
  (cd "$here/tools" && npm install --no-audit --no-fund --silent >/dev/null 2>&1) || echo "deps: npm install in tools/ failed; validator tests will skip" >&2
fi
