#!/usr/bin/python3
"""How judges read the true raises that 60-frame windows skip (issue 14 probe).

Every Bandai-Namco raise clip shorter than 60 frames, and every active or normal raise, read
whole (windows of 60 frames every 30, a short clip's last frame held, as `mocap classify`
reads it) by a style and a content classifier of each family. The judges trained on `mocap
windows` folders made without --pad-short have never seen these clips' cells (the active raises
give 1 training window), so this says how far a judge can read a transfer into those cells.

  PYTHONPATH=build/python /usr/bin/python3 bench/probes/short_raises.py DATA \\
      POS_STYLE POS_CONTENT EUL_STYLE EUL_CONTENT
"""
import collections
import glob
import os
import sys

import numpy as np

import mocap

D, ps, pc, es, ec = sys.argv[1:6]
fams = {"positions70": (mocap.load_run(ps), mocap.load_run(pc)),
        "euler70": (mocap.load_run(es), mocap.load_run(ec))}
tot = collections.Counter()
ok = collections.Counter()
read_as = collections.Counter()
for f in sorted(glob.glob(os.path.join(D, "dataset-2_raise-up-*.bvh"))):
    _, act, sty, _ = os.path.basename(f)[:-4].split("_")
    b = mocap.read_bvh(f)
    short = b.num_frames < 60
    if not short and sty not in ("active", "normal"):
        continue
    for lay, (sc, cc) in fams.items():
        w = mocap.windows(mocap.features(b, layout=lay), window=60, stride=30, pad_short=True)
        if len(w) == 0:
            continue
        _, p_s = sc.classify(w)
        _, p_c = cc.classify(w)
        rs = sc.style_names[int(np.argmax(p_s.mean(0)))]
        rc = cc.content_names[int(np.argmax(p_c.mean(0)))]
        k = (lay, sty, "shorter than 60 frames" if short else "60 frames or more")
        tot[k] += 1
        ok[k + ("content",)] += rc == act
        ok[k + ("style",)] += rs == sty
        read_as[(lay, sty, rc.split("-")[0])] += 1
for k in sorted(tot):
    print("%-11s %-9s %-22s clips %3d  activity read %.2f  style read %.2f"
          % (k + (tot[k], ok[k + ("content",)] / tot[k], ok[k + ("style",)] / tot[k])))
print("read as:", dict(sorted(read_as.items())))
