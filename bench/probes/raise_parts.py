#!/usr/bin/python3
"""Which part of a transferred raise makes the content judge read another activity (issue 14 probe).

For the first LIMIT raise clips of the test split, each with a style clip of another style
(seeded), the run's transfer is written as `mocap transfer` writes it (Run.transfer) and read
back as positions70 features. For each transfer the content classifier loses, one group of
columns at a time (arms, one arm, legs with the contact flags, torso and head, the root's
motion, the hands' heights) is swapped with the content clip's own, both ways: the transfer
with the content clip's group (how often that brings the raise back) and the content clip with
the transfer's group (how often that alone loses it).

  PYTHONPATH=build/python /usr/bin/python3 bench/probes/raise_parts.py W60 DATA RUN CONTENT_CLF \\
      [LIMIT] [SEED]
"""
import collections
import json
import os
import random
import sys

import numpy as np

import mocap

W, data, run_dir, clf = sys.argv[1:5]
limit = int(sys.argv[5]) if len(sys.argv) > 5 else 120
seed = int(sys.argv[6]) if len(sys.argv) > 6 else 1
m = json.load(open(os.path.join(W, "manifest.json")))
C = m["labels"]["content"]
run = mocap.load_run(run_dir)
cc = mocap.load_run(clf)


def joints(js):
    return [3 * j + k for j in js for k in range(3)]


groups = {"arms (joints 5-12)": joints(range(5, 13)), "right arm": joints(range(9, 13)),
          "left arm": joints(range(5, 9)), "legs and contacts": joints(range(13, 21)) + [66, 67, 68, 69],
          "torso and head": joints(range(0, 5)), "root motion": [63, 64, 65],
          "hand heights": [3 * 8 + 1, 3 * 12 + 1]}


def read(f):
    _, p = cc.classify(mocap.windows(f, window=60, stride=30, pad_short=True))
    return cc.content_names[int(np.argmax(p.mean(0)))]


labelled = [c for c in m["clips"] if c["split"] == "test" and c.get("style", -1) >= 0]
raises = [c for c in labelled if C[c["content"]].startswith("raise")]
rng = random.Random(seed)
res = collections.Counter()
n = lost = 0
for c in raises[:limit]:
    others = [x for x in labelled if x["style"] != c["style"]]
    s = others[rng.randrange(len(others))]
    cb = mocap.read_bvh(os.path.join(data, c["file"]))
    out = run.transfer(cb, mocap.read_bvh(os.path.join(data, s["file"])))
    ft = mocap.features(out, layout="positions70")
    fc = mocap.features(cb, layout="positions70")
    k = min(len(ft), len(fc))
    ft, fc = ft[:k].copy(), fc[:k].copy()
    act = C[c["content"]]
    n += 1
    if read(ft) == act:
        continue
    lost += 1
    for g, cols in groups.items():
        h = ft.copy()
        h[:, cols] = fc[:, cols]
        res[(g, "back")] += read(h) == act
        h = fc.copy()
        h[:, cols] = ft[:, cols]
        res[(g, "loses")] += read(h) != act
print("raise pairs %d, lost by the judge %d" % (n, lost))
print("%-20s %-36s %s" % ("group", "transfer + content's group: raise back", "content + transfer's group: raise lost"))
for g in groups:
    print("%-20s %-36.2f %.2f" % (g, res[(g, "back")] / max(1, lost), res[(g, "loses")] / max(1, lost)))
