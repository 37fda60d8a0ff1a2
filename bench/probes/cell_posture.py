#!/usr/bin/python3
"""Whose posture does a transfer give a raise: its own cell's, or the waves' (issue 14 probe)?

For LIMIT pairs of whole test clips (a content clip in turn, a style clip of another style,
every other pair also of another activity; seeded by SEED, as guard_cross.py), the run's
residual transfer at strength 1 is taken as features (Run.transfer_features) and split into the
content clip and the change d the style makes. Over the raises, the mean of d over the clip
(the posture change, 63 joint-position columns, metres) is compared with the shift the training
split's cells hold for that activity between the two styles (the mean of its windows in the
target style less the mean in the content's style), and with the shift of the wave of the same
hand. Then four transfers are decoded (mocap.decode, feet pinned) and read by the positions70
judges, as whole clips:
  model                the run's transfer;
  cellmean             the content clip plus its cell's mean shift only (true labels: an oracle);
  cellmeansd           that, and each column's spread scaled as the cells' spreads differ;
  model+cellmean       the run's change with its clip mean replaced by the cell's mean shift.
The oracles use the true labels, which `mocap transfer` does not have: they say where the
content is lost, not what the product can do.

  PYTHONPATH=build/python /usr/bin/python3 bench/probes/cell_posture.py W60 DATA RUN \\
      STYLE_CLF CONTENT_CLF [LIMIT] [SEED]
"""
import collections
import os
import sys

import numpy as np

import mocap
from probe_pairs import probe_setup, read_clip, test_pairs

W, data, run_dir, run, sc, cc, limit, seed, m, S, C = probe_setup(sys.argv)
X = np.load(os.path.join(W, "train/windows.npy"))
L = np.load(os.path.join(W, "train/labels.npy"))  # content, style per window
nc, ns = len(C), len(S)
M = np.zeros((nc, ns, X.shape[2]))
SD = np.zeros((nc, ns, X.shape[2]))
wm, wsd = X.mean(1), X.std(1)
for c in range(nc):
    for s in range(ns):
        k = (L[:, 0] == c) & (L[:, 1] == s)
        if k.any():
            M[c, s], SD[c, s] = wm[k].mean(0), wsd[k].mean(0)
cols = slice(0, 63)


def read(b):
    return read_clip(b, sc, cc)


tot = collections.Counter()
dist = collections.Counter()
n = raises = 0
names = ["model", "cellmean", "cellmeansd", "model+cellmean"]
for c, s in test_pairs(m, limit, seed):
    cb = mocap.read_bvh(os.path.join(data, c["file"]))
    sb = mocap.read_bvh(os.path.join(data, s["file"]))
    f1 = run.transfer_features(cb, sb, strength=1.0, residual=True)
    f0 = run.transfer_features(cb, sb, strength=0.0, residual=True)
    ci, si, ti = c["content"], c["style"], s["style"]
    shift = (M[ci, ti] - M[ci, si])[cols]
    d = f1 - f0
    var = {"model": f1}
    g = f0.copy()
    g[:, cols] += shift
    var["cellmean"] = g
    g = f0.copy()
    mu = f0[:, cols].mean(0)
    ratio = SD[ci, ti, cols] / np.maximum(SD[ci, si, cols], 1e-6)
    g[:, cols] = (f0[:, cols] - mu) * ratio + mu + shift
    var["cellmeansd"] = g
    g = f1.copy()
    g[:, cols] += shift - d[:, cols].mean(0)
    var["model+cellmean"] = g
    is_raise = C[ci].startswith("raise")
    if is_raise:
        raises += 1
        wave = C.index(C[ci].replace("raise-up", "wave"))
        wshift = (M[wave, ti] - M[wave, si])[cols]
        dm = d[:, cols].mean(0)
        dist["model to own cell"] += np.linalg.norm(dm - shift)
        dist["model to wave cell"] += np.linalg.norm(dm - wshift)
        dist["own cell to wave cell"] += np.linalg.norm(shift - wshift)
        dist["own cell shift"] += np.linalg.norm(shift)
        dist["model shift"] += np.linalg.norm(dm)
    truth = (S[ti], C[ci])
    for name in names:
        r = read(mocap.decode(var[name], layout="positions70", fps=30.0, pin_feet=True))
        tot[(name, "style")] += r[0] == truth[0]
        tot[(name, "content")] += r[1] == truth[1]
        tot[(name, "both")] += r == truth
        if is_raise:
            tot[(name, "raise")] += r[1] == truth[1]
    n += 1
print("pairs %d (raises %d), seed %d, run %s" % (n, raises, seed, run_dir))
for name in names:
    print("%-15s style %.3f  content %.3f  both %.3f  raises kept %.3f" %
          (name, tot[(name, "style")] / n, tot[(name, "content")] / n, tot[(name, "both")] / n,
           tot[(name, "raise")] / max(1, raises)))
print("raises, posture change (norm of the mean change of 63 position columns, m):")
for k in ["model shift", "own cell shift", "model to own cell", "model to wave cell",
          "own cell to wave cell"]:
    print("  %-22s %.3f" % (k, dist[k] / max(1, raises)))
