#!/usr/bin/python3
"""A strength per pair chosen by one family of judges, scored by the other (issue 14 probe).

For each of LIMIT pairs of whole test clips (a content clip in turn, a style clip of another
style, every other pair also of another activity; seeded by SEED), the run's residual transfer
at strengths 1.0, 0.85 and 0.7 is written as `mocap transfer` writes it (Run.transfer) and read
by two families of judges: positions70 classifiers and euler70 classifiers. A guard takes the
first strength at which its family reads the content clip's activity as it reads the content
clip, and the style clip's style as it reads the style clip (no label is used). Each guard is
then scored by both families against the true labels; only the score by the family that did
not choose counts.

  PYTHONPATH=build/python /usr/bin/python3 bench/probes/guard_cross.py W60 DATA RUN \\
      POS_STYLE POS_CONTENT EUL_STYLE EUL_CONTENT [LIMIT] [SEED]
"""
import collections
import json
import os
import sys

import mocap
from probe_pairs import read_clip, test_pairs

W, data, run_dir, ps, pc, es, ec = sys.argv[1:8]
limit = int(sys.argv[8]) if len(sys.argv) > 8 else 200
seed = int(sys.argv[9]) if len(sys.argv) > 9 else 1
strengths = [1.0, 0.85, 0.7]
m = json.load(open(os.path.join(W, "manifest.json")))
S, C = m["labels"]["style"], m["labels"]["content"]
run = mocap.load_run(run_dir)
J = {"pos": ("positions70", mocap.load_run(ps), mocap.load_run(pc)),
     "eul": ("euler70", mocap.load_run(es), mocap.load_run(ec))}


def read(fam, b):
    lay, sc, cc = J[fam]
    return read_clip(b, sc, cc, lay)


cache = {}


def bvh(f):
    if f not in cache:
        cache[f] = mocap.read_bvh(os.path.join(data, f))
    return cache[f]


tot = collections.Counter()
used = collections.Counter()
n = 0
for c, s in test_pairs(m, limit, seed):
    cb, sb = bvh(c["file"]), bvh(s["file"])
    own = {f: (read(f, sb)[0], read(f, cb)[1]) for f in J}
    res = [{f: read(f, run.transfer(cb, sb, strength=a, residual=True)) for f in J} for a in strengths]
    truth = (S[s["style"]], C[c["content"]])
    for ev in J:
        tot[(ev, "strength 1")] += res[0][ev] == truth
        for g in J:
            k = next((k for k, r in enumerate(res) if r[g] == own[g]), 0)
            tot[(ev, "guard by " + g)] += res[k][ev] == truth
            if ev == "pos":
                used[(g, strengths[k])] += 1
        tot[(ev, "oracle")] += any(r[ev] == truth for r in res)
    n += 1
for k in sorted(tot):
    print("judged by %-4s %-14s both %.3f" % (k[0], k[1], tot[k] / n))
print("pairs", n, "strengths the guards used:", dict(sorted(used.items())))
