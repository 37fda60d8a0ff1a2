#!/bin/sh
# blender_oracle.sh SCRIPT BLENDER ARG... : runs tests/cmake/SCRIPT in headless Blender with the
# arguments after it (bvh_blender_oracle.py: MOCAP FILE...; scene_blender_oracle.py: MOCAP TMP
# FILE...); exit 77 (skipped) when a data file (an argument ending in .bvh) is missing.
script="$1"; blender="$2"; shift 2
for f in "$@"; do
  case "$f" in
    *.bvh) [ -f "$f" ] || { echo "missing $f: Blender oracle skipped (see ../shared/data/README.md)"; exit 77; } ;;
  esac
done
exec "$blender" -b --factory-startup --python-exit-code 1 \
  --python "$(dirname "$0")/$script" -- "$@"
