"""Reading BVH into NumPy arrays from Python (issue 17): the `mocap` module against PyMO's
BVHParser (the parser Python users know) and against the CLI reading the same files
(`mocap info --quiet`), in one run, REPS times interleaved.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_read.py [--pymo DIR] [--sample N]

- mocap: `mocap.read_bvh(f).motion` for every Bandai clip (2,902), one thread.
- PyMO: `BVHParser().parse(f)` (a pandas frame of the channels) on every Nth clip (--sample,
  default every 29th: 100 clips), scaled to all clips. PyMO is not in Debian and PyPI is not
  reachable here: give a checkout (--pymo DIR, the folder holding pymo/; the project never
  commits it). It needs Debian's python3-pandas.
- the CLI: `mocap info --quiet` over every clip, one process.
Figures: docs/bench-bvh.md ("From Python").
"""
import argparse
import glob
import os
import subprocess
import sys
import time

import mocap

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser()
ap.add_argument("--data", default=os.environ.get(
    "MOCAP_BANDAI_DIR", os.path.join(here, "..", "build/data/Bandai-Namco-Research-Motiondataset-2/data")))
ap.add_argument("--pymo", default=os.environ.get("PYMO_DIR", ""))
ap.add_argument("--sample", type=int, default=29)
ap.add_argument("--reps", type=int, default=int(os.environ.get("REPS", "3")))
ap.add_argument("--mocap", default=os.path.join(here, "..", "build/bin/mocap"))
a = ap.parse_args()
files = sorted(glob.glob(os.path.join(a.data, "*.bvh")))
if not files:
    sys.exit(f"no clips under {a.data} (scripts/unpack-data.sh)")
sample = files[::a.sample]

parser = None
if a.pymo:
    sys.path.insert(0, a.pymo)
    try:
        from pymo.parsers import BVHParser
        parser = BVHParser
    except ImportError as e:
        print(f"PyMO not usable ({e}); its rows are left out")


def timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def read_mocap():
    frames = 0
    for f in files:
        frames += mocap.read_bvh(f).motion.shape[0]
    return frames


def read_pymo():
    for f in sample:
        parser().parse(f)


def read_cli():
    subprocess.run([a.mocap, "info", "--quiet", *files], check=True)


rows = {"mocap": [], "pymo (sample)": [], "cli": []}
for _ in range(a.reps):
    rows["mocap"].append(timed(read_mocap))
    rows["cli"].append(timed(read_cli))
    if parser:
        rows["pymo (sample)"].append(timed(read_pymo))
best = {k: min(v) for k, v in rows.items() if v}
print(f"{len(files)} clips, {read_mocap()} frames; best of {a.reps}")
print(f"  mocap.read_bvh(...).motion, all clips: {best['mocap']:.2f} s")
print(f"  mocap info --quiet, all clips (CLI):   {best['cli']:.2f} s "
      f"(the module at {best['mocap'] / best['cli']:.2f}x the CLI's time)")
if parser:
    scaled = best["pymo (sample)"] * len(files) / len(sample)
    print(f"  PyMO BVHParser, {len(sample)} clips: {best['pymo (sample)']:.2f} s, "
          f"scaled to all: {scaled:.0f} s")
    print(f"  the module is {scaled / best['mocap']:.0f}x faster than PyMO (target 50x)")
