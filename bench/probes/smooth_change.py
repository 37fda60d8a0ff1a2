#!/usr/bin/python3
"""Is a raise lost to a swing the style adds, or to its posture (issue 14 probe)?

For LIMIT pairs of whole test clips (the pairing of guard_cross.py, seeded by SEED), the run's
residual transfer at strength 1 is split into the content clip and the change d the style makes
(Run.transfer_features at strengths 1 and 0). The 63 joint-position columns of d are then
low-passed in time (a Gaussian of SIGMA frames) or replaced by their mean over the clip, added
back, decoded (mocap.decode, feet pinned) and read whole by the positions70 judges. If the
content came back as d is smoothed, the style would be adding a swing; if it does not, what
loses the activity is the slow part of d, the posture.

  PYTHONPATH=build/python /usr/bin/python3 bench/probes/smooth_change.py W60 DATA RUN \\
      STYLE_CLF CONTENT_CLF [LIMIT] [SEED]
"""
import collections
import os
import sys

import numpy as np

import mocap
from probe_pairs import probe_setup, read_clip, test_pairs

W, data, run_dir, run, sc, cc, limit, seed, m, S, C = probe_setup(sys.argv)


def read(b):
    return read_clip(b, sc, cc)


def gauss(d, sigma):
    r = int(3 * sigma)
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    pad = np.pad(d, ((r, r), (0, 0)), mode="edge")
    return np.stack([np.convolve(pad[:, j], k, mode="valid") for j in range(d.shape[1])], 1)


variants = {"as is": None, "gaussian 2": 2, "gaussian 4": 4, "gaussian 8": 8, "clip mean": 0}
tot = collections.Counter()
n = 0
cols = slice(0, 63)
for c, s in test_pairs(m, limit, seed):
    cb = mocap.read_bvh(os.path.join(data, c["file"]))
    sb = mocap.read_bvh(os.path.join(data, s["file"]))
    f1 = run.transfer_features(cb, sb, strength=1.0, residual=True)
    f0 = run.transfer_features(cb, sb, strength=0.0, residual=True)
    d = f1 - f0
    truth = (S[s["style"]], C[c["content"]])
    for name, sigma in variants.items():
        dd = d.copy()
        if sigma == 0:
            dd[:, cols] = d[:, cols].mean(0, keepdims=True)
        elif sigma:
            dd[:, cols] = gauss(d[:, cols], sigma)
        r = read(mocap.decode(f0 + dd, layout="positions70", fps=30.0, pin_feet=True))
        tot[(name, "style")] += r[0] == truth[0]
        tot[(name, "content")] += r[1] == truth[1]
        tot[(name, "both")] += r == truth
    n += 1
print("pairs %d, seed %d, run %s" % (n, seed, run_dir))
for name in variants:
    print("%-11s style %.3f  content %.3f  both %.3f" %
          (name, tot[(name, "style")] / n, tot[(name, "content")] / n, tot[(name, "both")] / n))
