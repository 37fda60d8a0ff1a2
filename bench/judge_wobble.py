#!/usr/bin/python3
"""How much change a content classifier's reading of a true clip survives, with no model at all.

Each true test clip of the chosen activities (a windows folder's test split, read from the BVH
files it was made from) gets a smooth random wobble: per joint and axis, a Gaussian offset every
half second (15 frames at 30 fps), linearly interpolated between, added to the positions70
joint columns of one body part. The clip is then read by the classifier as `mocap classify`
reads a clip (windows every half window, the last one at the end, a short clip's last frame
held; probabilities averaged), and the table gives the share still read as its activity.

Usage (Debian's Python, the module built):
  PYTHONPATH=build/python /usr/bin/python3 bench/judge_wobble.py CLASSIFIER_RUN WINDOWS_DIR \
      BVH_DIR [--activity raise] [--seed 1]
"""
import argparse
import json
import os
import sys

import numpy as np

import mocap

# mocap21 joint indices (positions70 columns 3j..3j+2).
PARTS = {
    "arms (shoulders to hands)": list(range(5, 13)),
    "legs (upper legs to toes)": list(range(13, 21)),
    "spine, neck and head": [1, 2, 3, 4],
    "every joint": list(range(21)),
}
AMPLITUDES = (0.01, 0.02, 0.03)  # metres, the standard deviation of the offsets


def read_as(classifier, frames):
    t = classifier.window
    if len(frames) < t:
        frames = np.concatenate([frames, np.repeat(frames[-1:], t - len(frames), 0)])
    hop = max(1, t // 2)
    w = mocap.windows(frames, t, hop)
    if (len(frames) - t) % hop:
        w = np.concatenate([w, frames[None, -t:]])
    _, p = classifier.classify(w.astype(np.float32))
    return int(p.mean(0).argmax())


def wobble(rng, frames, amplitude, columns, every=15):
    knots = rng.normal(0.0, amplitude, (len(frames) // every + 2, len(columns)))
    t = np.linspace(0, len(knots) - 1, len(frames))
    i = t.astype(int)
    f = (t - i)[:, None]
    out = frames.copy()
    out[:, columns] += knots[i] * (1 - f) + knots[np.minimum(i + 1, len(knots) - 1)] * f
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("classifier")
    ap.add_argument("windows")
    ap.add_argument("bvh_dir")
    ap.add_argument("--activity", default="raise", help="content names starting with this")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    clf = mocap.load_run(a.classifier)
    if clf.layout != "positions70":
        sys.exit("judge_wobble: the classifier must read positions70 windows")
    manifest = json.load(open(os.path.join(a.windows, "manifest.json")))
    names = manifest["labels"]["content"]
    clips = [c for c in manifest["clips"]
             if c["split"] == "test" and names[c["content"]].startswith(a.activity)]
    if not clips:
        sys.exit("judge_wobble: no test clip of an activity starting with " + a.activity)
    index = {n: i for i, n in enumerate(clf.content_names)}
    rng = np.random.default_rng(a.seed)
    kept = {(p, amp): 0 for p in PARTS for amp in AMPLITUDES}
    true = 0
    for c in clips:
        f = mocap.features(mocap.read_bvh(os.path.join(a.bvh_dir, c["file"])), "positions70",
                           clf.fps)
        want = index[names[c["content"]]]
        true += read_as(clf, f) == want
        for part, joints in PARTS.items():
            cols = [3 * j + k for j in joints for k in range(3)]
            for amp in AMPLITUDES:
                kept[(part, amp)] += read_as(clf, wobble(rng, f, amp, cols)) == want
    n = len(clips)
    print("%s on %d true test clips of '%s*' (%s): read right %.3f unchanged" %
          (a.classifier, n, a.activity, a.windows, true / n))
    print()
    print("| wobble on | " + " | ".join("%d cm" % round(100 * x) for x in AMPLITUDES) + " |")
    print("|---|" + "---|" * len(AMPLITUDES))
    for part in PARTS:
        print("| %s | " % part + " | ".join("%.3f" % (kept[(part, x)] / n) for x in AMPLITUDES) +
              " |")


if __name__ == "__main__":
    main()
