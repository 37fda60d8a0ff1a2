"""What the issue-14 probes share (not a probe itself): a whole clip read by a pair of judges, and
the seeded pairs of test clips that guard_cross.py, cell_posture.py and smooth_change.py use.
"""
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
