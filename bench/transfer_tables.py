#!/usr/bin/python3
"""Tables of bench/transfer_bandai.sh: whole-clip and window rows per model, mean and range
over the pairing seeds (eval-seed*/eval.json). Usage: transfer_tables.py OUT_DIR"""
import glob
import json
import os
import sys


def rng(values, fmt="%.3f"):
    lo, hi, mean = min(values), max(values), sum(values) / len(values)
    return (fmt % mean) + " (" + (fmt % lo) + "-" + (fmt % hi) + ")"


def main(out):
    evals = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(out, "eval-seed*", "eval.json")))]
    if not evals:
        sys.exit("no eval-seed*/eval.json under " + out)
    first = evals[0]
    print("seeds: %d; true test clips: style %.3f, content %.3f (%d clips); true windows: style %.3f, content %.3f"
          % (len(evals), first["clips"]["style_accuracy_true"], first["clips"]["content_accuracy_true"],
             first["clips"]["clips"], first["style_classifier"]["true"]["accuracy"],
             first["content_classifier"]["true"]["accuracy"]))
    print()
    print("| model | steps | transfer | clips: style / true | content / true | both | kinematic kept | kinematic with style | skating result / content | windows: style / true | content / true |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for i, m in enumerate(first["models"]):
        rows = [e["models"][i] for e in evals]
        c = [r["clips"] for r in rows]
        kin = [x.get("activity_kept") for x in c]
        kin_both = [x.get("both_activity") for x in c]
        have_kin = all(v is not None for v in kin)
        print("| %s | %d | %s %.2f%s%s | %s | %s | %s | %s | %s | %s / %s | %s | %s |" % (
            m["name"], m["steps"], c[0]["transfer"], c[0]["strength"],
            " + posture" if c[0].get("posture") else "",
            " + tempo" if c[0].get("tempo") else "",
            rng([x["style_hit_over_true"] for x in c], "%.2f"),
            rng([x["content_kept_over_true"] for x in c], "%.2f"),
            rng([x["both"] for x in c]),
            rng(kin) if have_kin else "-", rng(kin_both) if have_kin else "-",
            rng([x["skating_result"] for x in c]), rng([x["skating_content"] for x in c]),
            rng([r["style_accuracy_transfer"] / r["style_accuracy_true"] for r in rows], "%.2f"),
            rng([r["content_accuracy_transfer"] / r["content_accuracy_true"] for r in rows], "%.2f")))


if __name__ == "__main__":
    main(sys.argv[1])
