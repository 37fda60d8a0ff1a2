"""A tour of the `mocap` Python module, cell by cell (# %% cells run in Jupyter, VS Code or as
a plain script). It makes its own data with `mocap synth`, so it runs anywhere the project
is built:

    PYTHONPATH=build/python /usr/bin/python3 samples/python_tour.py [OUT_DIR]

(Debian's /usr/bin/python3, with python3-numpy; after `cmake --install build` the module is on
that Python's path and PYTHONPATH is not needed.)
"""
# %% Set-up: some labelled clips of the project's own, made by the CLI.
import os
import subprocess
import sys
import tempfile

import numpy as np

import mocap

out = sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="mocap-tour-")
here = os.path.dirname(os.path.abspath(__file__))
cli = os.environ.get("MOCAP_BIN", os.path.join(here, "..", "build", "bin", "mocap"))
subprocess.run([cli, "synth", "-o", f"{out}/clips", "--takes", "2", "-q"], check=True)
walk = f"{out}/clips/synth_walk_sad_001.bvh"

# %% A BVH file as arrays: the hierarchy, and the motion without a copy.
b = mocap.read_bvh(walk)
print(b)                                # <mocap.Bvh 21 joints, 60 frames at 30 fps>
print(b.joint_names[:4], b.parents[:4])
print(b.motion.shape, b.motion.dtype)   # frames x channels, degrees and file units
print(b.channels[0])                    # the root's channels, in file order

# %% Forward kinematics: every joint's world position, End Sites too.
p = b.positions()                       # frames x joints x 3, float32, file units
head = b.joint_names.index("Head")
print("head height over the clip:", p[:, head, 1].min(), "to", p[:, head, 1].max())

# %% Edit the motion in place and write it back (atomically; what `mocap convert` writes).
b.motion[:, 1] += 0.05                  # lift the root 5 cm
b.write(f"{out}/lifted.bvh")

# %% Errors are Python exceptions with the file, line and column.
try:
    mocap.parse_bvh("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n}\n", "broken.bvh")
except mocap.ParseError as e:
    print(f"{e.source} line {e.line} column {e.column}: {e.message}")

# %% Onto the canonical skeleton, to the 70 features a frame, and into windows.
canon = mocap.retarget(b)               # mocap21, metres, Y up
f = mocap.features(b, "positions70", fps=30)
w = mocap.windows(f, window=30, stride=5)
print(canon, f.shape, w.shape)
back = mocap.decode(f)                  # features back to a BVH on mocap21

# %% Export to glTF, and a page that plays clips side by side in a browser.
mocap.export_gltf([b], f"{out}/walk.glb", names=["walk"])
try:
    mocap.view([walk, f"{out}/walk.glb"], f"{out}/walk.html", ["BVH", "glTF"])
    print("open", f"{out}/walk.html")
except mocap.IoError as e:              # three.js not installed (scripts/deps.sh)
    print("no page:", e)

# %% Models: train a small one with the CLI, then use it from Python.
if mocap.has_models:
    subprocess.run([cli, "windows", f"{out}/clips", "-o", f"{out}/windows", "--window", "30",
                    "--stride", "5", "-q"], check=True)
    subprocess.run([cli, "train", "--data", f"{out}/windows", "-o", f"{out}/adain",
                    "--max-steps", "30", "--threads", "1", "-q"], check=True)
    run = mocap.load_run(f"{out}/adain")
    print(run.kind, run.style_names)
    proud = f"{out}/clips/synth_run_proud_001.bvh"
    result = run.transfer(walk, proud)  # the BVH `mocap transfer` writes, byte for byte
    result.write(f"{out}/walk_as_proud.bvh")
    windows = np.load(f"{out}/windows/test/windows.npy")
    print("reconstructed:", run.reconstruct(windows[:4]).shape)
    print("to a named style:", run.transfer_windows(windows[:4], "angry").shape)
print("outputs in", out)
