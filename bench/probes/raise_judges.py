#!/usr/bin/python3
"""How content judges read the real raises of one split (issue 14 probe).

Every raise clip of SPLIT in the windows folder W (its manifest's clips; with --pad-short the
clips shorter than a window are among them), read whole by each content judge as `mocap eval`
reads a clip (windows of 60 frames every 30, a short clip's last frame held, the class of the
highest mean probability), grouped by style active / other and by length (shorter than a window
or not). Prints each group's share read as its own activity.

  PYTHONPATH=build/python /usr/bin/python3 bench/probes/raise_judges.py DATA W SPLIT \\
      NAME=RUN:LAYOUT [NAME=RUN:LAYOUT ...]
e.g. clf=/tmp/runs/clf_content:positions70 eclf=/tmp/runs/eclf_content:euler70
"""
import collections
import json
import os
import sys

import numpy as np

import mocap

data, wdir, split = sys.argv[1:4]
judges = {}
for arg in sys.argv[4:]:
    name, rest = arg.split("=", 1)
    run, layout = rest.rsplit(":", 1)
    judges[name] = (mocap.load_run(run), layout)
m = json.load(open(os.path.join(wdir, "manifest.json")))
contents, styles = m["labels"]["content"], m["labels"]["style"]
window = m["window"]
tab = collections.defaultdict(collections.Counter)
for c in m["clips"]:
    activity = contents[c["content"]]
    if c["split"] != split or not activity.startswith("raise"):
        continue
    style = styles[c["style"]]
    key = ("active" if style == "active" else "other styles",
           "shorter than %d frames" % window if c.get("padded", 0) > 0 else
           "%d frames or more" % window)
    bvh = mocap.read_bvh(os.path.join(data, c["file"]))
    tab[key]["clips"] += 1
    for name, (judge, layout) in judges.items():
        w = mocap.windows(mocap.features(bvh, layout=layout), window=window,
                          stride=max(1, window // 2), pad_short=True)
        if len(w) == 0:
            continue
        _, p = judge.classify(w)
        tab[key][name] += judge.content_names[int(np.argmax(p.mean(axis=0)))] == activity
print("| raises (%s) | clips | %s |" % (split, " | ".join(judges)))
print("|---|---|%s" % ("---|" * len(judges)))
for key in sorted(tab):
    t = tab[key]
    print("| %s, %s | %d | %s |" % (key[0], key[1], t["clips"],
                                    " | ".join("%.2f" % (t[n] / t["clips"]) for n in judges)))
