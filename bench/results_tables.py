#!/usr/bin/env python3
"""The tables of docs/RESULTS.md from `mocap eval` reports (eval.json), beside the paper's.

    python3 bench/results_tables.py OUT/eval/eval.json [more eval.json ...]

Models are matched by run name (the run folder's name); a name found in several reports is
taken from the last one. Prints Markdown: Table 1a (Parzen), Table 1b (G2T / T2G), Table 2
(style accuracy of transferred windows) and the transfer table with the 0.8x / 0.9x targets.
"""
import json
import sys

PAPER_LL = {"saae": "1730 ± 11", "svae": "1719 ± 19", "model1": "1796 ± 11",
            "model2-2dim": "1809 ± 11", "model2-3dim": "1815 ± 11", "model2-5dim": "1808 ± 10"}
PAPER_G2T = {"saae": ("1.11", "0.926"), "svae": ("1.08", "0.90"), "model1": ("0.9069", "0.835"),
             "model2-5dim": ("0.8274", "0.766")}
PAPER_STYLE = {"true": "82%", "model1": "45.33%", "model2-2dim": "41.58%",
               "model2-3dim": "48.02%", "model2-5dim": "55.52%"}
ORDER = ["saae", "svae", "model1", "model2-2dim", "model2-3dim", "model2-5dim"]


def main(paths):
    models, truth = {}, None
    for p in paths:
        j = json.load(open(p))
        truth = j
        for m in j["models"]:
            models[m["name"]] = m
    names = [n for n in ORDER if n in models] + [n for n in models if n not in ORDER]
    st = truth["style_classifier"]["true"]["accuracy"]
    ct = truth["content_classifier"]["true"]["accuracy"]

    print("Table 1a: Parzen log-likelihood of test windows\n")
    print("| model | paper (Emilya) | ours | steps |")
    print("|---|---|---|---|")
    for n in names:
        p = models[n]["parzen"]
        print(f"| {n} | {PAPER_LL.get(n, '–')} | {p['mean']:.1f} ± {p['std']:.1f} | "
              f"{models[n]['steps']} |")

    print("\nTable 1b: G2T / T2G (lower is better)\n")
    print("| model | paper G2T | paper T2G | ours G2T | ours T2G | generated set |")
    print("|---|---|---|---|---|---|")
    for n in names:
        m = models[n]
        pg, pt = PAPER_G2T.get(n, ("–", "–"))
        print(f"| {n} | {pg} | {pt} | {m['g2t']:.3f} | {m['t2g']:.3f} | {m['generated_set']} |")

    print("\nTable 2 and the targets: classifiers on true and on transferred test windows\n")
    print("| model | paper style acc. | ours style acc. | / true | ours content acc. | / true |"
          " rec. MSE | content acc. of reconstructions |")
    print("|---|---|---|---|---|---|---|---|")
    print(f"| true test windows | {PAPER_STYLE['true']} | {st:.1%} | 1 | {ct:.1%} | 1 | – | – |")
    for n in names:
        m = models[n]
        if m.get("style_accuracy_transfer") is None:
            continue
        s, c = m["style_accuracy_transfer"], m["content_accuracy_transfer"]
        r = m.get("content_accuracy_reconstruction")  # absent in reports before it existed
        rec = "–" if r is None else f"{r:.1%}"
        print(f"| {n} | {PAPER_STYLE.get(n, '–')} | {s:.1%} | {s / st:.2f} | {c:.1%} | "
              f"{c / ct:.2f} | {m['reconstruction_mse']:.4f} | {rec} |")
    print(f"\nTargets: style >= 0.80 of true ({0.8 * st:.1%}), content >= 0.90 of true "
          f"({0.9 * ct:.1%}).")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
