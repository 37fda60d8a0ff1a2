#!/bin/sh
# bvh_blender_oracle.sh BLENDER MOCAP FILE... : runs bvh_blender_oracle.py in headless Blender;
# exit 77 (skipped) when a data file is missing.
blender="$1"; mocap="$2"; shift 2
for f in "$@"; do
  [ -f "$f" ] || { echo "missing $f: BVH oracle skipped (see ../shared/data/README.md)"; exit 77; }
done
exec "$blender" -b --factory-startup --python-exit-code 1 \
  --python "$(dirname "$0")/bvh_blender_oracle.py" -- "$mocap" "$@"
