#!/usr/bin/python3
"""Whole-clip transfer scores against training minutes, as a PNG (issue 14: the curve of the
default recipe). Each point is one run of `mocap eval ... --run-transfer --clip-pairs N --seed S`
over several pairing seeds (eval-seed*/eval.json under a folder): the mean, with a bar from the
lowest to the highest seed. Three series: style hit / true, content kept / true, and both at
once; dashed lines at the targets (0.9, 0.9, 0.8).

Usage: transfer_curve.py OUT.png MINUTES:EVAL_DIR:MODEL [MINUTES:EVAL_DIR:MODEL ...]
  MODEL: the run's name in the eval (its folder name, as in the tables of transfer_tables.py).
Also prints the points as a Markdown table. Needs only the standard library (Debian's
/usr/bin/python3): the PNG is written with zlib, the labels with a 5x7 font below."""
import glob
import json
import os
import struct
import sys
import zlib

# 5x7 glyphs, one string of 7 rows of 5 bits per character.
FONT = {
    "0": "01110 10001 10011 10101 11001 10001 01110", "1": "00100 01100 00100 00100 00100 00100 01110",
    "2": "01110 10001 00001 00010 00100 01000 11111", "3": "11110 00001 00001 01110 00001 00001 11110",
    "4": "00010 00110 01010 10010 11111 00010 00010", "5": "11111 10000 11110 00001 00001 10001 01110",
    "6": "00110 01000 10000 11110 10001 10001 01110", "7": "11111 00001 00010 00100 01000 01000 01000",
    "8": "01110 10001 10001 01110 10001 10001 01110", "9": "01110 10001 10001 01111 00001 00010 01100",
    ".": "00000 00000 00000 00000 00000 01100 01100", "/": "00001 00010 00010 00100 01000 01000 10000",
    "-": "00000 00000 00000 11111 00000 00000 00000", "(": "00010 00100 01000 01000 01000 00100 00010",
    ")": "01000 00100 00010 00010 00010 00100 01000", ":": "00000 01100 01100 00000 01100 01100 00000",
    ",": "00000 00000 00000 00000 01100 00100 01000", " ": "00000 00000 00000 00000 00000 00000 00000",
    "a": "00000 00000 01110 00001 01111 10001 01111", "b": "10000 10000 10110 11001 10001 10001 11110",
    "c": "00000 00000 01110 10000 10000 10001 01110", "d": "00001 00001 01101 10011 10001 10001 01111",
    "e": "00000 00000 01110 10001 11111 10000 01110", "f": "00110 01001 01000 11100 01000 01000 01000",
    "g": "00000 01111 10001 10001 01111 00001 01110", "h": "10000 10000 10110 11001 10001 10001 10001",
    "i": "00100 00000 01100 00100 00100 00100 01110", "j": "00010 00000 00110 00010 00010 10010 01100",
    "k": "10000 10000 10010 10100 11000 10100 10010", "l": "01100 00100 00100 00100 00100 00100 01110",
    "m": "00000 00000 11010 10101 10101 10001 10001", "n": "00000 00000 10110 11001 10001 10001 10001",
    "o": "00000 00000 01110 10001 10001 10001 01110", "p": "00000 00000 11110 10001 11110 10000 10000",
    "q": "00000 00000 01101 10011 01111 00001 00001", "r": "00000 00000 10110 11001 10000 10000 10000",
    "s": "00000 00000 01110 10000 01110 00001 11110", "t": "01000 01000 11100 01000 01000 01001 00110",
    "u": "00000 00000 10001 10001 10001 10011 01101", "v": "00000 00000 10001 10001 10001 01010 00100",
    "w": "00000 00000 10001 10001 10101 10101 01010", "x": "00000 00000 10001 01010 00100 01010 10001",
    "y": "00000 00000 10001 10001 01111 00001 01110", "z": "00000 00000 11111 00010 00100 01000 11111",
}
SERIES = [("style / true", "style_hit_over_true", (40, 90, 200), 0.9),
          ("content / true", "content_kept_over_true", (200, 60, 40), 0.9),
          ("both", "both", (40, 150, 60), 0.8)]


class Canvas:
    def __init__(self, w, h):
        self.w, self.h = w, h
        self.px = bytearray([255] * (w * h * 3))

    def dot(self, x, y, c):
        x, y = int(round(x)), int(round(y))
        if 0 <= x < self.w and 0 <= y < self.h:
            i = 3 * (y * self.w + x)
            self.px[i:i + 3] = bytes(c)

    def rect(self, x0, y0, x1, y1, c):
        for y in range(int(y0), int(y1)):
            for x in range(int(x0), int(x1)):
                self.dot(x, y, c)

    def line(self, x0, y0, x1, y1, c, width=1, dash=0):
        n = int(max(abs(x1 - x0), abs(y1 - y0))) + 1
        for k in range(n + 1):
            if dash and (k // dash) % 2:
                continue
            t = k / n
            x, y = x0 + (x1 - x0) * t, y0 + (y1 - y0) * t
            for d in range(-(width // 2), width - width // 2):
                self.dot(x + (d if abs(y1 - y0) > abs(x1 - x0) else 0),
                         y + (d if abs(y1 - y0) <= abs(x1 - x0) else 0), c)

    def text(self, x, y, s, c=(40, 40, 40), scale=2):
        for ch in s:
            rows = FONT.get(ch, FONT[" "]).split()
            for r, bits in enumerate(rows):
                for b, on in enumerate(bits):
                    if on == "1":
                        self.rect(x + b * scale, y + r * scale, x + (b + 1) * scale,
                                  y + (r + 1) * scale, c)
            x += 6 * scale

    def png(self, path):
        raw = b"".join(b"\x00" + bytes(self.px[3 * y * self.w:3 * (y + 1) * self.w])
                       for y in range(self.h))
        def chunk(tag, data):
            return (struct.pack(">I", len(data)) + tag + data +
                    struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))
        body = (b"\x89PNG\r\n\x1a\n" +
                chunk(b"IHDR", struct.pack(">IIBBBBB", self.w, self.h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
        tmp = path + ".tmp"
        with open(tmp, "wb") as f:
            f.write(body)
        os.replace(tmp, path)


def points(spec):
    minutes, folder, model = spec.split(":", 2)
    rows = []
    for p in sorted(glob.glob(os.path.join(folder, "eval-seed*", "eval.json"))):
        e = json.load(open(p))
        match = [m for m in e["models"] if m["name"] == model]
        if not match:
            sys.exit("%s: no model named %s (have %s)" % (p, model, [m["name"] for m in e["models"]]))
        rows.append(match[0])
    if not rows:
        sys.exit("no eval-seed*/eval.json under " + folder)
    return float(minutes), rows


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out = sys.argv[1]
    pts = sorted(points(s) for s in sys.argv[2:])
    W, H, L, R, T, B = 900, 530, 90, 220, 50, 70
    cv = Canvas(W, H)
    xmax = max(m for m, _ in pts) * 1.05
    ylo, yhi = 0.4, 1.0
    X = lambda m: L + (W - L - R) * m / xmax
    Y = lambda v: T + (H - T - B) * (yhi - v) / (yhi - ylo)
    grey = (200, 200, 200)
    for k in range(7):
        v = ylo + 0.1 * k
        cv.line(L, Y(v), W - R, Y(v), grey)
        cv.text(L - 50, Y(v) - 7, "%.1f" % v)
    step = 10 if xmax > 30 else 5
    for m in range(0, int(xmax) + 1, step):
        cv.line(X(m), T, X(m), H - B, grey)
        cv.text(X(m) - 6 * len(str(m)), H - B + 10, str(m))
    cv.line(L, H - B, W - R, H - B, (0, 0, 0))
    cv.line(L, T, L, H - B, (0, 0, 0))
    cv.text(L + 120, H - 30, "training minutes (one command)")
    cv.text(L, 12, "whole test clips against true clips, %d pairing seeds a point" % len(pts[0][1]))
    print("| minutes | steps | style / true | content / true | both |")
    print("|---|---|---|---|---|")
    for m, rows in pts:
        vals = [[r["clips"][key] for r in rows] for _, key, _, _ in SERIES]
        print("| %g | %d | %s |" % (m, rows[0]["steps"], " | ".join(
            "%.3f (%.3f-%.3f)" % (sum(v) / len(v), min(v), max(v)) for v in vals)))
    for i, (name, key, colour, target) in enumerate(SERIES):
        cv.line(L, Y(target), W - R, Y(target), colour, dash=6)
        prev = None
        for m, rows in pts:
            v = [r["clips"][key] for r in rows]
            mean = sum(v) / len(v)
            x = X(m) + (i - 1) * 4
            cv.line(x, Y(min(v)), x, Y(max(v)), colour, width=2)
            cv.rect(x - 4, Y(mean) - 4, x + 5, Y(mean) + 5, colour)
            if prev:
                cv.line(prev[0], prev[1], x, Y(mean), colour, width=2)
            prev = (x, Y(mean))
        cv.rect(W - R + 20, T + 30 * i + 4, W - R + 34, T + 30 * i + 18, colour)
        cv.text(W - R + 42, T + 30 * i + 4, name)
    cv.text(W - R + 20, T + 110, "dashed: targets")
    cv.text(W - R + 20, T + 130, "(0.9, 0.9, 0.8)")
    cv.text(W - R + 20, T + 160, "bars: seed range")
    cv.png(out)
    print("wrote " + out)


if __name__ == "__main__":
    main()
