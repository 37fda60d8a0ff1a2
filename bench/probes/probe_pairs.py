"""What the issue-14 probes share (not a probe itself): a whole clip read by a pair of judges, and
the seeded pairs of test clips that guard_cross.py, cell_posture.py and smooth_change.py use.
"""
import json
import os
import random

import numpy as np

import mocap


def read_clip(clip, style_clf, content_clf, layout="positions70"):
    """(style, activity) the judges read on a whole clip: the class of the highest mean
    probability over 60-frame windows every 30 frames (short clips padded), as `mocap eval`."""
    w = mocap.windows(mocap.features(clip, layout=layout), window=60, stride=30, pad_short=True)
    out = []
    for clf in (style_clf, content_clf):
        _, p = clf.classify(w)
        out.append(int(np.argmax(p.mean(axis=0))))
    return style_clf.style_names[out[0]], content_clf.content_names[out[1]]


def test_pairs(manifest, limit, seed):
    """(content clip, style clip) manifest entries: the labelled test clips shuffled by seed, the
    first `limit` in turn, each with a style clip of another style, every other pair (the even
    ones) also of another activity."""
    test = [c for c in manifest["clips"] if c["split"] == "test" and c.get("style", -1) >= 0]
    rng = random.Random(seed)
    rng.shuffle(test)
    for i, c in enumerate(test[:limit]):
        others = [x for x in test
                  if x["style"] != c["style"] and (i % 2 or x["content"] != c["content"])]
        yield c, others[rng.randrange(len(others))]


def probe_setup(argv):
    """What cell_posture.py and smooth_change.py read from `W60 DATA RUN STYLE_CLF CONTENT_CLF
    [LIMIT] [SEED]`: (windows folder, data folder, run folder, run, style judge, content judge,
    limit (200), seed (1), manifest, style names, content names)."""
    W, data, run_dir, ps, pc = argv[1:6]
    limit = int(argv[6]) if len(argv) > 6 else 200
    seed = int(argv[7]) if len(argv) > 7 else 1
    m = json.load(open(os.path.join(W, "manifest.json")))
    return (W, data, run_dir, mocap.load_run(run_dir), mocap.load_run(ps), mocap.load_run(pc),
            limit, seed, m, m["labels"]["style"], m["labels"]["content"])
