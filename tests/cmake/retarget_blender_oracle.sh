#!/bin/sh
# retarget_blender_oracle.sh BLENDER MOCAP TMP BANDAI_CLIP CMU_RIG MIXAMO_CLIP XSENS_RIG: the
# cross-rig retargets of issue 15 (Bandai -> CMU -> Bandai, Mixamo -> Xsens -> Mixamo, Bandai ->
# Mixamo), written by `mocap retarget --to`, then read by Blender's BVH importer against `mocap
# positions` (bvh_blender_oracle.py: every joint, 1e-4 of the height). So the bone directions and
# feet that tests/mocap/retarget_rig_test.cpp checks by FK hold as Blender reads the files too.
# Exit 77 (skipped) when a data file is missing.
blender="$1"; mocap="$2"; tmp="$3"; bandai="$4"; cmu="$5"; mixamo="$6"; xsens="$7"
for f in "$bandai" "$cmu" "$mixamo" "$xsens"; do
  [ -f "$f" ] || { echo "missing $f: retarget Blender oracle skipped (see ../shared/data/README.md)"; exit 77; }
done
mkdir -p "$tmp" || exit 1
set -e
"$mocap" retarget "$bandai" "$tmp/bandai_on_cmu.bvh" --to "$cmu" -q
"$mocap" retarget "$tmp/bandai_on_cmu.bvh" "$tmp/bandai_on_cmu_on_bandai.bvh" --to "$bandai" -q
"$mocap" retarget "$mixamo" "$tmp/mixamo_on_xsens.bvh" --to "$xsens" -q
"$mocap" retarget "$tmp/mixamo_on_xsens.bvh" "$tmp/mixamo_on_xsens_on_mixamo.bvh" --to "$mixamo" -q
"$mocap" retarget "$bandai" "$tmp/bandai_on_mixamo.bvh" --to "$mixamo" -q
set +e
exec sh "$(dirname "$0")/blender_oracle.sh" bvh_blender_oracle.py "$blender" "$mocap" \
  "$tmp/bandai_on_cmu.bvh" "$tmp/bandai_on_cmu_on_bandai.bvh" "$tmp/mixamo_on_xsens.bvh" \
  "$tmp/mixamo_on_xsens_on_mixamo.bvh" "$tmp/bandai_on_mixamo.bvh"
