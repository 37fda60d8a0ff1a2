# Blender oracle for `mocap convert --onto` (issue 15): each character gets a Bandai clip as a new
# animation, and Blender 3.4's glTF importer (io_scene_gltf2) must read the output with one
# armature, as many as the character itself gives, and with the new animation as an action.
# Played by Blender at three frames, every joint's world position (its bone's head) must be where
# the project's own reader of the written file puts it (`mocap.read_motion(OUT, animation=...)`,
# through assimp: another reader of the same bytes), within 1e-4 of the character's height. Where
# Blender's pose differs (on Mannequiny's legs and CesiumMan's arms Blender 3.4 is off by up to
# 2.5 cm, though no node has a non-uniform scale), the reader must agree with the glTF
# specification's own rule instead, evaluated here from the file's JSON and buffer (each node's
# translation, rotation and scale, from the new animation's keys where it has them, composed
# from the root): the script prints both figures.
#
#   blender -b --factory-startup --python tests/cmake/onto_blender_oracle.py -- \
#       MOCAP PYTHON_MODULE_DIR TMP CLIP CHARACTER[=MAP]...
#
# Blender's axes are Z up: a glTF point (x, y, z) is Blender's (x, -z, y). Blender 3.4's glTF
# importer uses numpy.bool, which Debian's numpy 1.24 no longer has: it is put back as bool.
# Exit 0 all agree, 1 a mismatch, 77 nothing to compare (missing files or module).
import json
import os
import sys

import numpy

numpy.bool = bool  # noqa: E305  (see above)

import bpy  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from blender_support import run_json, script_args  # noqa: E402

argv = script_args(5, "blender -b --python onto_blender_oracle.py -- MOCAP PYDIR TMP CLIP "
                      "CHARACTER[=MAP]...")
mocap, pydir, tmp, clip, characters = argv[0], argv[1], argv[2], argv[3], argv[4:]
for f in [clip] + [c.split("=")[0] for c in characters]:
    if not os.path.isfile(f):
        print(f"missing {f}: --onto Blender oracle skipped")
        sys.exit(77)
if not any(n.startswith("mocap") for n in os.listdir(pydir)):
    print(f"no Python module in {pydir}: --onto Blender oracle skipped")
    sys.exit(77)
os.makedirs(tmp, exist_ok=True)
ANIM = "oracle_clip"

READ = """
import json, sys
import mocap
b = mocap.read_motion(sys.argv[1], animation=sys.argv[2])
p = b.positions()
frames = [int(f) for f in sys.argv[3].split(",")]
print(json.dumps({"joints": list(b.joint_names),
                  "positions": [[[float(v) for v in p[f, j]] for j in range(p.shape[1])] for f in frames]}))
"""


def spec_positions(path, anim, frames):
    """World position of every node named, at the given key indices: glTF 2.0's node rules."""
    import struct

    data = open(path, "rb").read()
    jl = struct.unpack_from("<I", data, 12)[0]
    g = json.loads(data[20:20 + jl])
    blob = data[20 + jl + 8:]

    def accessor(i):
        a = g["accessors"][i]
        v = g["bufferViews"][a["bufferView"]]
        n = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[a["type"]]
        at = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        return numpy.frombuffer(blob, numpy.float32, a["count"] * n, at).reshape(a["count"], n)

    nodes = g["nodes"]
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}
    an = next(a for a in g["animations"] if a.get("name") == anim)
    keyed = [(c["target"]["node"], c["target"]["path"], accessor(an["samplers"][c["sampler"]]["output"]))
             for c in an["channels"]]
    out = []
    for f in frames:
        trs = [[numpy.array(n.get("translation", [0, 0, 0]), float),
                numpy.array(n.get("rotation", [0, 0, 0, 1]), float),
                numpy.array(n.get("scale", [1, 1, 1]), float),
                numpy.array(n["matrix"], float).reshape(4, 4).T if "matrix" in n else None]
               for n in nodes]
        for node, path_, values in keyed:
            trs[node][{"translation": 0, "rotation": 1, "scale": 2}[path_]] = values[min(f, len(values) - 1)]
            trs[node][3] = None

        def local(i):
            t, q, sc, m = trs[i]
            if m is not None:
                return m
            x, y, z, w = q / numpy.linalg.norm(q)
            r = numpy.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                             [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                             [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
            m = numpy.eye(4)
            m[:3, :3] = r * sc
            m[:3, 3] = t
            return m

        at, meshed = {}, {}
        for i, n in enumerate(nodes):
            m, k = local(i), i
            while k in parent:
                k = parent[k]
                m = local(k) @ m
            # A repeated name means its first node that holds no mesh, as in the reader.
            name = n.get("name")
            if name not in at or (meshed[name] and "mesh" not in n):
                at[name], meshed[name] = m[:3, 3], "mesh" in n
        out.append(at)
    return out


def armatures_of(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.context.scene.render.fps = 30  # the clip's rate: Blender frame k is key k
    # Rest pose from the nodes (glTF: a node no channel moves keeps its own TRS), not guessed from
    # the inverse bind matrices, which is what Blender would pose an unanimated bone in.
    bpy.ops.import_scene.gltf(filepath=path, guess_original_bind_pose=False)
    return [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]


failures = 0
compared = 0
for item in characters:
    char, _, cmap = item.partition("=")
    stem = os.path.splitext(os.path.basename(char))[0]
    out = os.path.join(tmp, stem + "_onto.glb")
    cmd = [mocap, "convert", clip, "--onto", char, "-o", out, "--animation", ANIM, "--json"]
    if cmap:
        cmd += ["--onto-map", cmap]
    report = run_json(cmd)
    height = report["character"]["height"]
    own = len(armatures_of(char))
    arms = armatures_of(out)
    acts = [a for a in bpy.data.actions if a.name.startswith(ANIM)]
    if len(arms) != 1 or len(arms) != own or not acts:
        print(f"FAIL {stem}: Blender reads {len(arms)} armature(s) (the character alone: {own}), "
              f"actions {[a.name for a in acts]}")
        failures += 1
        continue
    arm = arms[0]
    if arm.animation_data is None:
        arm.animation_data_create()
    # Only the new animation: Blender puts every animation of the file on NLA tracks, which would
    # move the bones the new one does not key.
    for track in arm.animation_data.nla_tracks:
        track.mute = True
    arm.animation_data.action = acts[0]
    last = int(round(acts[0].frame_range[1]))
    frames = sorted({0, last // 2, last})
    env = dict(os.environ, PYTHONPATH=pydir)
    ours = run_json(["/usr/bin/python3", "-c", READ, out, ANIM, ",".join(map(str, frames))],
                    env=env)
    index = {n: i for i, n in enumerate(ours["joints"])}
    names = [b.name for b in arm.pose.bones if b.name in index]
    if len(names) < len(arm.pose.bones) // 2:
        print(f"FAIL {stem}: only {len(names)} of Blender's {len(arm.pose.bones)} bones are joints "
              f"of the file as read")
        failures += 1
        continue
    spec = spec_positions(out, ANIM, frames)
    tol = 1e-4 * height
    worst_b, worst_s, where = 0.0, 0.0, ""
    for fi, f in enumerate(frames):
        bpy.context.scene.frame_set(f)
        for name in names:
            h = arm.matrix_world @ arm.pose.bones[name].head
            x, y, z = ours["positions"][fi][index[name]]
            d = max(abs(h[0] - x), abs(h[1] + z), abs(h[2] - y))
            worst_b = max(worst_b, d)
            if d > tol:
                sx, sy, sz = spec[fi][name]
                ds = max(abs(sx - x), abs(sy - y), abs(sz - z))
                if ds > worst_s:
                    worst_s, where = ds, f"{name} frame {f}"
            compared += 1
    ok = worst_s <= tol
    failures += 0 if ok else 1
    note = (f"Blender agrees within {worst_b:.3g}" if worst_b <= tol else
            f"Blender off by up to {worst_b:.3g}; where it is, the glTF rule agrees within "
            f"{worst_s:.3g}" + (f" (worst at {where})" if where else ""))
    print(f"{'ok  ' if ok else 'FAIL'} {stem}: 1 armature, action {acts[0].name!r} ({last + 1} "
          f"frames), {len(names)} bones at frames {frames}: {note} "
          f"(tolerance {tol:.3g} = 1e-4 x height {height:.4g})")

print(f"compared {compared} positions on {len(characters)} characters; {failures} failure(s)")
sys.exit(1 if failures else (77 if compared == 0 else 0))
