#!/usr/bin/env python3
"""BD-rate (Bjontegaard, cubic fit of log rate against PSNR, integrated over the overlapping
PSNR range) of every method family in an `ibrac compare` results.json against every other.

Usage: scripts/bd_rate.py results.json [--anchor FAMILY] [--codec-bytes] [--range LO HI] [--table]
Prints each family's RD points (bits per pixel, mean RGB PSNR against the full R_M render)
and the BD-rate of FAMILY (default ibrac-video) against each other family: negative means
FAMILY needs that many percent fewer bits at equal PSNR. --codec-bytes rates the video coding by
its AV1 units and depth alone (without the archive's container: headers, cameras, checksums,
index), as the baselines' bytes are their packets alone. --range integrates only over the part
of the overlap within LO..HI dB (the issue's targets hold from 36 to 46). --table prints only the
BD-rates, as the rows of a markdown table (against, BD-rate, PSNR range) for docs/results.md."""
import json
import sys

import numpy as np


def bd_rate(a, b, clip=(-np.inf, np.inf)):
    """Average bit-rate difference of a against b (percent) over their common PSNR range."""
    ra, pa = np.log(np.array([p[0] for p in a])), np.array([p[1] for p in a])
    rb, pb = np.log(np.array([p[0] for p in b])), np.array([p[1] for p in b])
    lo, hi = max(pa.min(), pb.min(), clip[0]), min(pa.max(), pb.max(), clip[1])
    if hi <= lo or len(a) < 4 or len(b) < 4:
        return None
    fa, fb = np.polyint(np.polyfit(pa, ra, 3)), np.polyint(np.polyfit(pb, rb, 3))
    da = (np.polyval(fa, hi) - np.polyval(fa, lo)) / (hi - lo)
    db = (np.polyval(fb, hi) - np.polyval(fb, lo)) / (hi - lo)
    return (np.exp(da - db) - 1) * 100, lo, hi


def main():
    args = sys.argv[1:]
    anchor = "ibrac-video"
    if "--anchor" in args:
        i = args.index("--anchor")
        anchor = args[i + 1]
        del args[i:i + 2]
    clip = (-np.inf, np.inf)
    if "--range" in args:
        i = args.index("--range")
        clip = (float(args[i + 1]), float(args[i + 2]))
        del args[i:i + 3]
    codecBytes = "--codec-bytes" in args
    table = "--table" in args
    args = [a for a in args if a not in ("--codec-bytes", "--table")]
    r = json.load(open(args[0]))
    pixels = r["frames"] * r["width"] * r["height"]
    fam = {}
    for m in r["methods"]:
        if m["family"] == "ibrac" and m["method"] != "ibrac":
            continue
        name = m["family"] if m["family"] != "libx265" else "x265"
        if "low delay" in m["method"]:
            name += "-lowdelay"
        if "realtime" in m["method"]:
            name += "-realtime"
        if "zerolatency" in m["method"]:
            name += "-zerolatency"
        if "GBR" in m["method"]:
            name += "-gbr"
        if "4:4:4" in m["method"]:
            name += "-444"
        if "screen content" in m["method"]:
            name += "-screen"
        if m["psnrMean"] == "inf":
            continue  # a lossless point lies on no rate-distortion curve
        p = float(m["psnrMean"])
        bpp = m["bitsPerPixel"]
        if codecBytes and "containerBytes" in m:
            bpp -= 8.0 * m["containerBytes"] / pixels
        fam.setdefault(name, []).append((bpp, p, m["method"]))
    if not table:
        print(f"{r['frames']} frames {r['width']}x{r['height']} of {r['volume']}")
        for name, pts in fam.items():
            print(f"{name}: " + ", ".join(f"{b:.4f} bpp {p:.2f} dB" for b, p, _ in sorted(pts)))
    if anchor not in fam:
        return
    for name, pts in fam.items():
        if name == anchor:
            continue
        res = bd_rate(fam[anchor], pts, clip)
        if res and table and res[2] - res[1] < 1.0:
            print(f"| {name} | (overlap under 1 dB) | {res[1]:.1f}-{res[2]:.1f} dB |")
        elif res and table:
            print(f"| {name} | {res[0]:+.1f} % | {res[1]:.1f}-{res[2]:.1f} dB |")
        elif res:
            print(f"BD-rate {anchor} vs {name}: {res[0]:+.1f} % ({res[1]:.1f}-{res[2]:.1f} dB)")


if __name__ == "__main__":
    main()
