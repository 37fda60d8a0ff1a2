#!/usr/bin/python3
"""Judge the whole-clip transfers of a `mocap eval` with classifiers that read other features.

`mocap eval --run-transfer` judges each transfer with classifiers on the model's own layout
(positions70). Transfers are also scored elsewhere by classifiers trained on other features, so
this script takes the very pairs of an eval (eval.json, pairs_detail), transfers each again
through the Python module (`Run.transfer`, the path `mocap transfer` takes, written on the
content clip's own rig), and judges the result with a style and a content classifier trained on
windows of another layout (for example euler70: joint angles on mvn23, not joint positions).
A clip is judged as `mocap eval` judges one: windows every half window (the last frame held for
a clip shorter than one), the class of the highest mean probability.

Usage (Debian's python3, with the module built: PYTHONPATH=build/python):
  bench/judge_other_layout.py EVAL_DIR --style-classifier S --content-classifier C \
      --data BVH_DIR --windows W [--split test|val] [--runs RUN ...] [--strength S] [--mode decode/residual]
      [--posture] [--tempo run|on|off]
EVAL_DIR holds eval-seed*/eval.json; --windows is the judges' windows folder, whose test split
gives the judges' accuracy on true clips (the denominators). --runs: the run folders, in the
order of eval.json's models (default: the paths eval.json names).
"""
import argparse
import glob
import json
import os
import sys

import numpy as np

import mocap


def judge(clf, layout, window, bvh):
    frames = mocap.features(bvh, layout=layout)
    w = mocap.windows(frames, window=window, stride=max(1, window // 2), pad_short=True)
    if len(w) == 0:
        return None
    _, probs = clf.classify(w)
    return int(np.argmax(probs.mean(axis=0)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("eval_dir")
    ap.add_argument("--style-classifier", required=True)
    ap.add_argument("--content-classifier", required=True)
    ap.add_argument("--data", required=True, help="the folder of the BVH clips")
    ap.add_argument("--windows", required=True, help="the judges' windows folder (true clips)")
    ap.add_argument("--runs", nargs="*", default=None)
    ap.add_argument("--split", default="test", choices=["test", "val"],
                    help="the split of the true clips the judges are scored on (the eval's)")
    ap.add_argument("--max-pairs", type=int, default=0, help="the first N pairs of each seed")
    ap.add_argument("--max-true", type=int, default=0, help="the first N true test clips")
    ap.add_argument("--strength", type=float, default=None,
                    help="transfer residually at this strength instead of each run's stored "
                    "transfer (0: the content clip through the writer alone, the judges' "
                    "ceiling for the model's layout)")
    ap.add_argument("--mode", choices=["run", "decode", "residual"], default="run",
                    help="with --strength: the transfer mode (default residual); without: decode "
                    "or residual at strength 1 instead of each run's stored transfer")
    ap.add_argument("--tempo", choices=["run", "on", "off"], default="run",
                    help="the style's tempo (mocap transfer --tempo / --no-tempo); default: "
                    "each run's stored choice")
    ap.add_argument("--posture", action="store_true",
                    help="transfer with the cells' posture (mocap transfer --posture)")
    a = ap.parse_args()
    tempo = {"run": None, "on": True, "off": False}[a.tempo]
    sc, cc = mocap.load_run(a.style_classifier), mocap.load_run(a.content_classifier)
    if sc.layout != cc.layout or sc.window != cc.window:
        sys.exit("the two classifiers must read the same layout and window")
    layout, window = sc.layout, sc.window
    manifest = json.load(open(os.path.join(a.windows, "manifest.json")))
    styles, contents = manifest["labels"]["style"], manifest["labels"]["content"]
    cache = {}

    def clip(name):
        if name not in cache:
            cache[name] = mocap.read_bvh(os.path.join(a.data, name))
        return cache[name]

    # The judges on the true test clips: the denominators.
    hit_s = hit_c = n = 0
    for c in manifest["clips"]:
        if c["split"] != a.split or c.get("style", -1) < 0 or c.get("content", -1) < 0:
            continue
        if a.max_true and n >= a.max_true:
            break
        b = clip(c["file"])
        ps, pc = judge(sc, layout, window, b), judge(cc, layout, window, b)
        if ps is None:
            continue
        n += 1
        hit_s += sc.style_names[ps] == styles[c["style"]]
        hit_c += cc.content_names[pc] == contents[c["content"]]
    true_s, true_c = hit_s / n, hit_c / n
    print("judges (%s, window %d) on %d true %s clips: style %.3f, content %.3f"
          % (layout, window, n, a.split, true_s, true_c))
    evals = sorted(glob.glob(os.path.join(a.eval_dir, "eval-seed*", "eval.json")))
    if not evals:
        sys.exit("no eval-seed*/eval.json under " + a.eval_dir)
    rows = {}
    for path in evals:
        e = json.load(open(path))
        paths = a.runs or [m["run"] for m in e["models"]]
        for i, m in enumerate(e["models"]):
            run = mocap.load_run(paths[i])
            s_hit = c_kept = both = 0
            pairs = m["clips"]["pairs_detail"]
            if a.max_pairs:
                pairs = pairs[:a.max_pairs]
            for p in pairs:
                if a.strength is None and a.mode == "run":
                    out = run.transfer(clip(p["content_file"]), clip(p["style_file"]),
                                       posture=a.posture, tempo=tempo)
                else:
                    out = run.transfer(clip(p["content_file"]), clip(p["style_file"]),
                                       strength=1.0 if a.strength is None else a.strength,
                                       residual=a.mode != "decode", posture=a.posture, tempo=tempo)
                ps, pc = judge(sc, layout, window, out), judge(cc, layout, window, out)
                s = ps is not None and sc.style_names[ps] == p["target_style"]
                c = pc is not None and cc.content_names[pc] == p["content"]
                s_hit += s
                c_kept += c
                both += s and c
            k = len(pairs)
            rows.setdefault(m["name"], []).append((s_hit / k / true_s, c_kept / k / true_c, both / k))
            print("%s %s: %d pairs, style %.2f, content %.2f, both %.3f"
                  % (os.path.basename(os.path.dirname(path)), m["name"], k, *rows[m["name"]][-1]),
                  flush=True)
    print()
    print("| model | seeds | style hit / true | content kept / true | both |")
    print("|---|---|---|---|---|")
    for name, r in rows.items():
        cols = list(zip(*r))
        fmt = lambda v, f: (f % np.mean(v)) + " (" + (f % min(v)) + "-" + (f % max(v)) + ")"
        print("| %s | %d | %s | %s | %s |" % (name, len(r), fmt(cols[0], "%.2f"),
                                             fmt(cols[1], "%.2f"), fmt(cols[2], "%.3f")))


if __name__ == "__main__":
    main()
