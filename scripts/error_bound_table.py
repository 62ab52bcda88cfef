#!/usr/bin/env python3
"""The error-bounded comparison of an `ibrac compare` results.json as a markdown table: for each
bound E of the video coding's error-bounded rows (`--codecs video-error-bound`), its bits per
pixel and largest error beside the paper's error-bounded mode ("ibrac max error E") and JPEG-LS
near-lossless (CharLS, NEAR E), and the video coding's rate against JPEG-LS.

Usage: scripts/error_bound_table.py results.json"""
import json
import sys


def main():
    r = json.load(open(sys.argv[1]))
    methods = r["methods"]
    video = {m["bound"]: m for m in methods if m["family"] == "ibrac-video-error-bound"}
    paper = {}
    for m in methods:
        if m["family"] == "ibrac" and m["method"].startswith("ibrac max error "):
            paper[int(m["method"].split()[3])] = m
    jpegls = {m["near"]: m for m in methods if m["family"] == "jpeg-ls"}
    print("| E | video + layer bpp (largest error) | paper's mode bpp | JPEG-LS bpp (largest error)"
          " | video against JPEG-LS |")
    print("|---|---|---|---|---|")
    for e in sorted(video):
        v = video[e]
        p = f"{paper[e]['bitsPerPixel']:.3f}" if e in paper else "not run"
        j = jpegls.get(e)
        js = f"{j['bitsPerPixel']:.3f} ({j['maxError']})" if j else "not run"
        ratio = f"{(v['bitsPerPixel'] / j['bitsPerPixel'] - 1) * 100:+.1f} %" if j else ""
        print(f"| {e} | {v['bitsPerPixel']:.3f} ({v['maxError']}) | {p} | {js} | {ratio} |")


if __name__ == "__main__":
    main()
