# Blender oracle for BVH reading: Blender's own BVH importer (io_anim_bvh) against
# `mocap positions --json`, world joint positions at a few frames, tolerance 1e-4 of the
# height (`mocap info --json`).
#
#   blender -b --factory-startup --python tests/cmake/bvh_blender_oracle.py -- MOCAP FILE...
#   (tests/cmake/blender_oracle.sh runs it for CTest)
#
# Exit 0 all agree, 1 a mismatch, 77 nothing to compare (missing files). Blender 3.4's importer
# opens files with mode 'rU', which Python 3.11 removed: open() is wrapped to map it to 'r'.
# The importer runs with an identity axis matrix, so positions stay in the file's units and
# axes. Compared: every joint's bone head; an End Site where Blender keeps it as its parent's
# bone tail (the parent's only child, offset longer than Blender's 0.001 minimum bone length).
# Blender joins blank-separated name words with '_'.
import os
import sys

import bpy
from mathutils import Matrix

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from blender_support import bvh_importer, run_json, script_args  # noqa: E402

import_bvh = bvh_importer()
argv = script_args(2, "blender -b --python bvh_blender_oracle.py -- MOCAP FILE...")
mocap, files = argv[0], argv[1:]


worst_overall = 0.0
failures = 0
compared = 0
for path in files:
    info = run_json([mocap, "info", "--json", path])[0]  # always an array
    n = info["frames"]
    frames = sorted({1, max(1, n // 2), n})
    ours = run_json([mocap, "positions", path, "--json", "--frames",
                     ",".join(map(str, frames))])
    tol = 1e-4 * info["height"]

    bpy.ops.wm.read_factory_settings(use_empty=True)
    import_bvh.load(bpy.context, path, target="ARMATURE", rotate_mode="NATIVE",
                    global_matrix=Matrix.Identity(4), update_scene_duration=True,
                    report=lambda *a: None)
    arm = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    bones = arm.pose.bones
    names = list(ours["joints"].keys())
    worst, where = 0.0, ""
    for fi, f in enumerate(frames):
        bpy.context.scene.frame_set(f)
        for name in names:
            ref = None
            if name.endswith("_end"):
                parent = "_".join(name[:-4].split())
                b = bones.get(parent)
                if b is None or len(b.children) != 0:
                    continue
                # Blender lengthens bones of 0.001 or less: no End Site position to compare.
                pe, pp = ours["joints"][name][fi], ours["joints"].get(name[:-4], [None] * len(frames))[fi]
                if pp is None or sum((pe[k] - pp[k]) ** 2 for k in range(3)) ** 0.5 <= 0.0011:
                    continue
                ref = arm.matrix_world @ b.tail
            else:
                b = bones.get("_".join(name.split()))
                if b is None:
                    print(f"{path}: Blender has no bone {name!r}")
                    failures += 1
                    continue
                ref = arm.matrix_world @ b.head
            p = ours["joints"][name][fi]
            d = max(abs(p[k] - ref[k]) for k in range(3))
            compared += 1
            if d > worst:
                worst, where = d, f"{name} frame {f}"
    ok = worst <= tol
    failures += 0 if ok else 1
    worst_overall = max(worst_overall, worst / max(info["height"], 1e-9))
    print(f"{'ok  ' if ok else 'FAIL'} {path}: frames {frames}, worst {worst:.3g} at {where} "
          f"(tolerance {tol:.3g} = 1e-4 x height {info['height']:.4g})")

print(f"compared {compared} positions in {len(files)} files; worst {worst_overall:.3g} of the "
      f"height; {failures} failure(s)")
sys.exit(1 if failures else (77 if compared == 0 else 0))
