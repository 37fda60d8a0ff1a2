#!/usr/bin/python3
"""Mutation fuzzer of the `mocap` commands that read BVH (issue 16).

Takes real BVH files, mutates each many times (truncate, flip bytes, replace, duplicate or
drop lines, huge and non-finite numbers, header counts, CRLF, tabs, bytes that are not UTF-8),
runs every command that reads BVH and writes BVH, glTF, .npy or PNG on every mutant, and
checks what a script relies on:

  - no crash (a signal) and no hang (--timeout seconds);
  - the exit code is 0, 1 or 2;
  - a failure prints one message that names the input file (and counts those that also give
    line and column: FILE:LINE:COL);
  - an exit 0 writes a valid file: BVH that `mocap info` reads back, .npy that NumPy loads with
    finite values, PNG with its signature and IEND chunk, glTF that the Khronos validator
    (node tools/validate.mjs, when installed) passes with no error;
  - nothing is left beside the outputs (no temporary files).

  fuzz/mutate_cli.py --mocap build/bin/mocap --mutants 5000 --seed 1 --json out.json FILES...

Exit status 0 when every check held, 1 otherwise; the report lists the first failures with
the mutant kept under --keep DIR for replay. Use Debian's /usr/bin/python3 (NumPy).
"""
import argparse
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
WEIRD_NUMBERS = [b"nan", b"inf", b"-inf", b"1e308", b"-1e308", b"1e-320", b"-0", b"0",
                 b"1e40", b"99999999999999999999", b"0x10", b"1,5", b"", b"-", b"1e", b"."]
HEADER_LINES = [b"Frames: 0", b"Frames: -3", b"Frames: 99999999", b"Frame Time: 0",
                b"Frame Time: -0.01", b"Frame Time: 1e-320", b"Frame Time: nan",
                b"CHANNELS 7 Xposition", b"CHANNELS 0", b"CHANNELS 3 Xrotation Yrotation Qrotation",
                b"OFFSET 1e308 0 0", b"OFFSET nan 0 0", b"JOINT \xff\xfe", b"JOINT \xc3\x28bad",
                b"End Site", b"}", b"{", b"MOTION", b"HIERARCHY", b"ROOT"]


def mutate(data, rng):
    """One to three random edits of `data` (bytes); returns the mutant and the edit names."""
    names = []
    for _ in range(rng.choice([1, 1, 1, 2, 3])):
        lines = data.split(b"\n")
        kind = rng.choice(["truncate", "flip", "replace_number", "weird_number", "dup_line",
                           "drop_line", "header", "crlf", "tabs", "non_utf8", "swap_lines",
                           "frames_count", "empty"])
        names.append(kind)
        if kind == "truncate" and data:
            data = data[: rng.randrange(len(data))]
        elif kind == "flip" and data:
            b = bytearray(data)
            for _ in range(rng.randint(1, 8)):
                b[rng.randrange(len(b))] = rng.randrange(256)
            data = bytes(b)
        elif kind in ("replace_number", "weird_number"):
            spans = [m.span() for m in NUMBER.finditer(data[:200000])]
            if spans:
                a, e = rng.choice(spans)
                new = (rng.choice(WEIRD_NUMBERS) if kind == "weird_number"
                       else str(rng.choice([rng.uniform(-1e6, 1e6), rng.randint(-5, 5)])).encode())
                data = data[:a] + new + data[e:]
        elif kind == "dup_line" and lines:
            i = rng.randrange(len(lines))
            lines.insert(i, lines[i])
            data = b"\n".join(lines)
        elif kind == "drop_line" and lines:
            del lines[rng.randrange(len(lines))]
            data = b"\n".join(lines)
        elif kind == "swap_lines" and len(lines) > 1:
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
            data = b"\n".join(lines)
        elif kind == "header" and lines:
            head = min(len(lines), 200)
            lines[rng.randrange(head)] = rng.choice(HEADER_LINES)
            data = b"\n".join(lines)
        elif kind == "frames_count":
            data = re.sub(rb"Frames:\s*\d+", b"Frames: " + str(rng.choice([0, 1, 2, 10**6, -1])).encode(),
                          data, count=1)
        elif kind == "crlf":
            data = data.replace(b"\n", b"\r\n")
        elif kind == "tabs":
            data = data.replace(b" ", b"\t")
        elif kind == "non_utf8" and data:
            i = rng.randrange(min(len(data), 4000))
            data = data[:i] + rng.choice([b"\xff", b"\xc3\x28", b"\x80\x80", b"\x00"]) + data[i:]
        elif kind == "empty":
            data = rng.choice([b"", b"\n", b"HIERARCHY\n", b"\xef\xbb\xbf"]) + (data if rng.random() < 0.5 else b"")
    return data, names


def shorten(data, limit):
    """A seed of at most about `limit` bytes that is still a valid BVH: its first frames, with
    the Frames: line saying how many."""
    if len(data) <= limit:
        return data
    m = re.search(rb"Frames:\s*\d+\s*\r?\n\s*Frame Time:[^\n]*\n", data)
    if not m:
        return data[: data.rfind(b"\n", 0, limit) + 1]
    head, body = data[: m.start()], data[m.end():].split(b"\n")
    keep, size = [], len(head) + 40
    for line in body:
        if size + len(line) > limit and keep:
            break
        if line.strip():
            keep.append(line)
            size += len(line) + 1
    frame_time = re.search(rb"Frame Time:[^\n]*\n", data[m.start():m.end()]).group(0)
    return head + b"Frames: %d\n" % len(keep) + frame_time + b"\n".join(keep) + b"\n"


def commands(mocap, src, out):
    """(name, argv, outputs) for every command on one mutant."""
    return [
        ("info", [mocap, "info", "--json", src], []),
        ("convert.bvh", [mocap, "convert", src, out + "/c.bvh"], [out + "/c.bvh"]),
        ("convert.glb", [mocap, "convert", src, out + "/c.glb"], [out + "/c.glb"]),
        ("positions.npy", [mocap, "positions", src, "-o", out + "/p.npy"], [out + "/p.npy"]),
        ("retarget", [mocap, "retarget", src, out + "/r.bvh", "-q"], [out + "/r.bvh"]),
        ("resample", [mocap, "resample", src, "-o", out + "/s.bvh", "--fps", "24"], [out + "/s.bvh"]),
        ("mirror", [mocap, "mirror", src, "-o", out + "/m.bvh"], [out + "/m.bvh"]),
        ("render", [mocap, "render", src, "-o", out + "/v.png", "--frames", "2", "--height", "40"],
         [out + "/v.png"]),
    ]


def valid_output(path, mocap, timeout, glbs):
    """None when `path` is a valid file of its kind, else why not; glTF files are queued."""
    if not os.path.isfile(path):
        return "exit 0 but no output"
    ext = os.path.splitext(path)[1].lower()
    data = open(path, "rb").read()
    if ext == ".bvh":
        r = subprocess.run([mocap, "info", "-q", path], capture_output=True, timeout=timeout)
        return None if r.returncode == 0 else "written BVH does not read back: " + r.stderr.decode(errors="replace")[:200]
    if ext == ".npy":
        import numpy
        try:
            a = numpy.load(path)
        except Exception as e:  # noqa: BLE001 - any failure is the finding
            return "written .npy does not load: %s" % e
        return None if numpy.all(numpy.isfinite(a)) else "written .npy holds non-finite values"
    if ext == ".png":
        ok = data.startswith(b"\x89PNG\r\n\x1a\n") and data[-12:-8] == b"\x00\x00\x00\x00" and data[-8:-4] == b"IEND"
        return None if ok else "written PNG is not a whole PNG"
    if ext in (".glb", ".gltf"):
        glbs.append(path)
        return None
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+", help="seed BVH files")
    ap.add_argument("--mocap", default="build/bin/mocap")
    ap.add_argument("--mutants", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds before a run counts as a hang")
    ap.add_argument("--validator", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools", "validate.mjs"))
    ap.add_argument("--keep", help="folder for the mutants that failed a check")
    ap.add_argument("--json", help="write the report here")
    ap.add_argument("--max-seed-bytes", type=int, default=400000, help="seeds larger than this are cut to whole lines")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    seeds = []
    for f in a.files:
        seeds.append((os.path.basename(f), shorten(open(f, "rb").read(), a.max_seed_bytes)))
    work = tempfile.mkdtemp(prefix="mocap-mutants-")
    counts = {"mutants": 0, "runs": 0, "exit0": 0, "exit1": 0, "exit2": 0, "crashes": 0, "hangs": 0,
              "bad_exit": 0, "no_message": 0, "message_without_file": 0, "located": 0,
              "invalid_output": 0, "leftovers": 0, "gltf_checked": 0, "gltf_invalid": 0}
    per_command = {}
    failures = []
    glbs = []
    start = time.time()

    def fail(kind, name, path, detail):
        failures.append({"check": kind, "command": name, "mutant": path, "detail": detail})
        if a.keep:
            os.makedirs(a.keep, exist_ok=True)
            shutil.copy(path, os.path.join(a.keep, os.path.basename(path)))

    for k in range(a.mutants):
        base, data = seeds[k % len(seeds)]
        mutant, edits = mutate(data, rng)
        mdir = os.path.join(work, "m%05d" % k)
        os.makedirs(mdir)
        src = os.path.join(mdir, "mutant%05d_%s" % (k, base))
        open(src, "wb").write(mutant)
        out = os.path.join(mdir, "out")
        os.makedirs(out)
        counts["mutants"] += 1
        for name, argv, outputs in commands(a.mocap, src, out):
            c = per_command.setdefault(name, {"0": 0, "1": 0, "2": 0, "other": 0})
            counts["runs"] += 1
            try:
                r = subprocess.run(argv, capture_output=True, timeout=a.timeout)
            except subprocess.TimeoutExpired:
                counts["hangs"] += 1
                c["other"] += 1
                fail("hang", name, src, "over %.0f s" % a.timeout)
                continue
            rc = r.returncode
            err = r.stderr.decode("utf-8", errors="replace")
            if rc < 0 or rc >= 128:
                counts["crashes"] += 1
                c["other"] += 1
                fail("crash", name, src, "exit %d: %s" % (rc, err[-300:]))
                continue
            if rc not in (0, 1, 2):
                counts["bad_exit"] += 1
                c["other"] += 1
                fail("exit code", name, src, "exit %d" % rc)
                continue
            c[str(rc)] += 1
            counts["exit%d" % rc] += 1
            if rc != 0:
                if not err.strip():
                    counts["no_message"] += 1
                    fail("no message", name, src, "exit %d with nothing on standard error" % rc)
                elif os.path.basename(src) not in err:
                    counts["message_without_file"] += 1
                    fail("message names no file", name, src, err.strip()[:300])
                if re.search(re.escape(os.path.basename(src)) + r":\d+:\d+", err):
                    counts["located"] += 1
            else:
                for o in outputs:
                    why = valid_output(o, a.mocap, a.timeout, glbs)
                    if why:
                        counts["invalid_output"] += 1
                        fail("invalid output", name, src, why)
            left = [f for f in os.listdir(out) if ".tmp" in f]
            if left:
                counts["leftovers"] += 1
                fail("temporary left", name, src, ", ".join(left))
            if rc != 0:
                for o in outputs:
                    if os.path.exists(o):
                        os.remove(o)
        if not a.keep or not failures or failures[-1]["mutant"] != src:
            pass
        if (k + 1) % 500 == 0:
            print("mutate_cli: %d of %d mutants, %.0f s" % (k + 1, a.mutants, time.time() - start), file=sys.stderr)
        # Keep glTF files for one validator batch; drop everything else.
        for f in os.listdir(out):
            p = os.path.join(out, f)
            if p not in glbs:
                os.remove(p)
    validator_ran = False
    if glbs and shutil.which("node") and os.path.isfile(a.validator):
        for i in range(0, len(glbs), 200):
            batch = glbs[i:i + 200]
            r = subprocess.run(["node", a.validator, "--json", "--allow-warnings"] + batch,
                               capture_output=True, timeout=600)
            if r.returncode == 77:
                break
            validator_ran = True
            counts["gltf_checked"] += len(batch)
            try:
                rep = json.loads(r.stdout.decode())
                files = rep if isinstance(rep, list) else rep.get("files", [])
                bad = [f for f in files if f.get("errors", 0) > 0]
            except (ValueError, AttributeError):
                bad = [{"file": b} for b in batch] if r.returncode != 0 else []
            counts["gltf_invalid"] += len(bad)
            for b in bad:
                fail("invalid glTF", "convert.glb", b.get("file", "?"), json.dumps(b)[:300])
    counts["seconds"] = round(time.time() - start, 1)
    report = {"seeds": [s[0] for s in seeds], "seed": a.seed, "counts": counts,
              "per_command": per_command, "gltf_validator": validator_ran,
              "failures": failures[:50], "failures_total": len(failures)}
    shutil.rmtree(work, ignore_errors=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=2)
    print(json.dumps({"counts": counts, "per_command": per_command, "failures_total": len(failures)}, indent=1))
    for f in failures[:10]:
        print("FAIL %(check)s %(command)s %(mutant)s: %(detail)s" % f, file=sys.stderr)
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
