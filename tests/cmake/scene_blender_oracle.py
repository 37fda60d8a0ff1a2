# Blender oracle for FBX and COLLADA reading (issue 15): Blender 3.4 imports each BVH file
# (io_anim_bvh, its Y up turned to Blender's Z up as the importer's defaults do, the file's units
# as Blender metres, its frame rate and frame count), exports it as
# binary FBX (Y up again, every frame baked, no key simplification, leaf bones at the End Sites,
# the scene's unit scale applied: 100 FBX centimetres per Blender metre) and as COLLADA (Blender's
# Z up, which the file declares and the reader turns back), and `mocap
# positions --json` of each export must give the BVH's own world positions, joint by joint
# (End Sites too: Blender's leaf bones are named as ours, <bone>_end), frame by frame, within
# 6e-5 of the clip's height, 0.1 mm on a 1.7 m figure. The skeleton read back must have the BVH's
# joints and no more (Blender keys its armature object on every frame, which the reader folds).
#
#   blender -b --factory-startup --python tests/cmake/scene_blender_oracle.py -- MOCAP TMP FILE...
#
# Blender's COLLADA export writes no leaf bones and no channel for a bone that holds still (Bandai's
# joint_Root), which the reader then folds into the bones below it, as scene.h says: those may be
# missing from its skeleton, nothing else. Where such a bone holds a location other than its rest
# (fairmotion's sinusoidal.bvh: a root at (-3, 6, 5) on every frame), the export loses it (the
# bone's matrix has the rest's), so the file is not compared as COLLADA, and the script says so.
# Blender's FBX export adds a leaf bone to a BVH joint without an End Site: extra <bone>_end
# joints are not compared, nor End Sites within 0.0011 of their parent (Blender lengthens such
# bones, as in the BVH oracle). Exit 0 all agree, 1 a mismatch, 77 nothing to compare (missing
# files).
import os
import sys

import bpy
from bpy_extras.io_utils import axis_conversion

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from blender_support import bvh_importer, run_json, script_args  # noqa: E402

import_bvh = bvh_importer()
argv = script_args(3, "blender -b --python scene_blender_oracle.py -- MOCAP TMP FILE...")
mocap, tmp, files = argv[0], argv[1], argv[2:]
os.makedirs(tmp, exist_ok=True)


failures = 0
compared = 0
worst_overall = {"FBX": 0.0, "COLLADA": 0.0}
for path in files:
    info = run_json([mocap, "info", "--json", path])[0]
    ours = run_json([mocap, "positions", path, "--json", "-q"])
    n = len(ours["frames"])
    tol = 6e-5 * info["height"]
    stem = os.path.splitext(os.path.basename(path))[0]

    bpy.ops.wm.read_factory_settings(use_empty=True)
    import_bvh.load(bpy.context, path, target="ARMATURE", rotate_mode="NATIVE",
                    global_matrix=axis_conversion(from_forward="-Z", from_up="Y").to_4x4(),
                    update_scene_fps=True, report=lambda *a: None)
    # The importer's own range ends a frame late, and never before frame 250.
    bpy.context.scene.frame_start = 1
    bpy.context.scene.frame_end = n
    # Bones whose every key is the same: the COLLADA export writes no channel for them.
    arm = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    moving = set()
    for fc in arm.animation_data.action.fcurves:
        keys = [k.co[1] for k in fc.keyframe_points]
        if keys and max(keys) - min(keys) > 1e-9 and fc.data_path.startswith('pose.bones["'):
            moving.add(fc.data_path.split('"')[1])
    bpy.context.scene.frame_set(1)
    still = {b.name for b in arm.pose.bones if b.name not in moving}
    posed = sorted(b.name for b in arm.pose.bones if b.name in still and
                   b.matrix_basis.to_translation().length > 1e-9)
    fbx = os.path.join(tmp, stem + ".fbx")
    dae = os.path.join(tmp, stem + ".dae")
    bpy.ops.export_scene.fbx(filepath=fbx, axis_forward="-Z", axis_up="Y", global_scale=1.0,
                             apply_unit_scale=True, add_leaf_bones=True, bake_anim=True,
                             bake_anim_use_all_actions=False, bake_anim_use_nla_strips=False,
                             bake_anim_simplify_factor=0.0)
    bpy.ops.wm.collada_export(filepath=dae, include_animations=True, sampling_rate=1,
                              keep_keyframes=True)

    for fmt, out, scale in (("FBX", fbx, 100.0), ("COLLADA", dae, 1.0)):
        if fmt == "COLLADA" and posed:
            print(f"skip {path} as COLLADA: Blender's export loses the location of still bones "
                  f"{posed[:3]}")
            continue
        back = run_json([mocap, "positions", out, "--json", "-q"])
        # Blender joins blank-separated name words with '_', as in the BVH oracle.
        want = {"_".join(name.split()): p for name, p in ours["joints"].items()}
        got = back["joints"]
        # End Sites Blender lengthened, measured from their parent.
        for j in list(want):
            par = want.get(j[:-4]) if j.endswith("_end") else None
            if par and all(sum((a[k] - b[k]) ** 2 for k in range(3)) ** 0.5 <= 0.0011
                           for a, b in zip(want[j], par)):
                del want[j]
                got.pop(j, None)
        missing = sorted(set(want) - set(got))
        extra = sorted(j for j in set(got) - set(want) if not (fmt == "FBX" and j.endswith("_end")))
        if fmt == "COLLADA":
            # End Sites, and the bones that hold still (no channel in the export).
            missing = [j for j in missing if not j.endswith("_end") and j not in still]
        want = {j: p for j, p in want.items() if j in got}
        m = len(back["frames"])
        if missing or extra or m != n:
            print(f"FAIL {path} as {fmt}: {m} frames for {n}; joints missing {missing[:5]}, "
                  f"extra {extra[:5]}")
            failures += 1
            continue
        worst, where = 0.0, ""
        for name, ps in want.items():
            qs = got[name]
            for f in range(n):
                p, q = ps[f], qs[f]
                d = max(abs(p[k] - q[k] / scale) for k in range(3))
                compared += 1
                if d > worst:
                    worst, where = d, f"{name} frame {f + 1}"
        ok = worst <= tol
        failures += 0 if ok else 1
        worst_overall[fmt] = max(worst_overall[fmt], worst / max(info["height"], 1e-9))
        print(f"{'ok  ' if ok else 'FAIL'} {path} as {fmt}: {len(want)} joints x {n} frames, worst "
              f"{worst:.3g} at {where} (tolerance {tol:.3g} = 6e-5 x height {info['height']:.4g})")

print(f"compared {compared} positions in {len(files)} files; worst of the height: FBX "
      f"{worst_overall['FBX']:.3g}, COLLADA {worst_overall['COLLADA']:.3g}; {failures} failure(s)")
sys.exit(1 if failures else (77 if compared == 0 else 0))
