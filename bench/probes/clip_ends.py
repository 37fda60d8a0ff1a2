"""How well a run decodes a whole clip's ends: test clips transferred onto their own style
(content = style = the clip, no tempo change), the hands' height error (m) over the first and
last K frames against the middle, and the last K frames' mean signed error (+: too high).

    PYTHONPATH=build/python /usr/bin/python3 bench/probes/clip_ends.py RUN WINDOWS DATA [N] [K]

WINDOWS is a windows folder (its manifest names the clips and their split), DATA the BVH folder.
"""
import json
import os
import sys

import numpy as np

import mocap

run_dir, windows, data = sys.argv[1:4]
n = int(sys.argv[4]) if len(sys.argv) > 4 else 40
k = int(sys.argv[5]) if len(sys.argv) > 5 else 4
HANDS = (8, 12)  # mocap21's left and right hands

m = json.load(open(os.path.join(windows, "manifest.json")))
clips = [c for c in m["clips"] if c["split"] == "test" and c["frames"] >= 60]
rng = np.random.default_rng(1)
pick = rng.choice(len(clips), size=min(n, len(clips)), replace=False)
run = mocap.load_run(run_dir)
first, middle, last, signed, short_last, full_last = [], [], [], [], [], []
for i in sorted(pick):
    f = mocap.features(mocap.read_bvh(os.path.join(data, clips[i]["file"])), "positions70", 30)
    out = run.transfer_features(f, f, tempo=False)
    t = min(len(f), len(out))
    e = np.stack([out[:t, 3 * j + 1] - f[:t, 3 * j + 1] for j in HANDS], 1)  # t x 2
    a = np.abs(e)
    first.append(a[:k].mean())
    middle.append(a[k:t - k].mean())
    last.append(a[t - k:].mean())
    signed.append(e[t - k:].mean())
    (short_last if (t - 60) % 10 else full_last).append(a[t - k:].mean())
print(f"{run_dir}: {len(pick)} test clips, hands' height error (m): first {k} frames "
      f"{np.mean(first):.3f}, middle {np.mean(middle):.3f}, last {k} {np.mean(last):.3f} "
      f"(signed {np.mean(signed):+.3f}); last {k} of the clips whose end no window of the stride "
      f"reaches {np.mean(short_last):.3f} ({len(short_last)} clips), of the others "
      f"{np.mean(full_last):.3f} ({len(full_last)})")
