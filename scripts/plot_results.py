#!/usr/bin/python3
"""Plots for docs/results.md from the results.json files `ibrac compare` writes (matplotlib).

Usage: plot_results.py OUT_DIR NAME:RESULTS_DIR [NAME:RESULTS_DIR ...]
Writes, per run NAME: NAME_rd.png (bits per pixel against PSNR, every method), NAME_fig9.png
(time per frame: A full render, B encoder, C decoder) and NAME_sparsity.png (residual %,
bytes and PSNR per frame); and NAME_fig6.png (residual image sizes as PNG, JPEG, GIF, ours).
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def num(v):
    return float("nan") if isinstance(v, str) else float(v)


def family(m):
    """The curve a row belongs to: its encoder, told apart by setting."""
    for key, fam in (("zerolatency", "libx264 zerolatency"), ("GBR", "libx265 GBR"),
                     ("realtime", "libaom-av1 realtime"), ("4:4:4", "libaom-av1 4:4:4")):
        if key in m["method"]:
            return fam
    if "low delay" in m["method"] and not m["family"].startswith("ibrac"):
        return m["family"] + " low delay"
    return m["family"]


def plot_run(out, name, res):
    methods = res["methods"]
    fig, ax = plt.subplots(figsize=(9, 6))
    families = {}
    for m in methods:
        families.setdefault(family(m), []).append(m)
    style = {"ibrac": ("o", "tab:red"), "mpeg1video": ("s", "tab:gray"),
             "libx264": ("^", "tab:blue"), "libx265": ("v", "tab:green"),
             "libx264 zerolatency": ("<", "tab:purple"), "libx264rgb": (">", "tab:cyan"),
             "libx265 GBR": ("D", "tab:olive"), "ibrac-video": ("*", "tab:red"),
             "jpeg-ls": ("X", "black"),
             "ibrac-video-nowarp": ("P", "tab:pink"),
             "ibrac-video-lowdelay": ("X", "tab:red"), "ibrac-video-stream": ("p", "tab:red"),
             "ibrac-video-error-bound": ("8", "darkred"), "libaom-av1": ("h", "tab:brown"),
             "libaom-av1 low delay": ("1", "tab:brown"),
             "libaom-av1 4:4:4": ("H", "tab:orange"), "libaom-av1 realtime": ("2", "tab:orange"),
             "libsvtav1": ("d", "tab:gray"), "libsvtav1 low delay": ("3", "tab:gray")}
    for fam, ms in families.items():
        marker, color = style.get(fam, ("x", "black"))
        xs = [m["bitsPerPixel"] for m in ms]
        ys = [num(m["psnrSequence"]) for m in ms]
        label = {"ibrac": "ibrac (settings)", "mpeg1video": "MPEG-1", "libx264": "H.264 x264 veryslow",
                 "libx265": "HEVC x265 slow", "libx264 zerolatency": "H.264 x264 zerolatency (streaming)",
                 "libx264rgb": "H.264 x264 RGB 4:4:4 veryslow", "libx265 GBR": "HEVC x265 GBR 4:4:4 slow",
                 "ibrac-video": "ibrac video (defaults)", "ibrac-video-nowarp": "ibrac video, low delay, no warp",
                 "ibrac-video-lowdelay": "ibrac video, low delay (AV1 + warp)",
                 "libaom-av1": "AV1 libaom good", "libaom-av1 4:4:4": "AV1 libaom 4:4:4 good",
                 "libsvtav1": "AV1 SVT-AV1 preset 8",
                 "ibrac-video-stream": "ibrac video, as a server streams",
                 "ibrac-video-error-bound": "ibrac video, max error E (0, 4, 8, 16)",
                 "libaom-av1 low delay": "AV1 libaom good, no look-ahead",
                 "libaom-av1 realtime": "AV1 libaom 4:4:4 realtime cpu-used 8",
                 "libsvtav1 low delay": "AV1 SVT-AV1 low delay",
                 "jpeg-ls": "JPEG-LS near-lossless (CharLS, intra)"}.get(fam, fam)
        order = sorted(range(len(xs)), key=lambda i: xs[i])
        ax.plot([xs[i] for i in order], [ys[i] for i in order], marker=marker, color=color,
                label=label, linestyle="none" if fam in ("ibrac", "mpeg1video") else "-")
    ax.set_xscale("log")
    ax.set_ylim(top=min(ax.get_ylim()[1], 58))  # the exact points far above stay off the plot
    ax.set_xlabel("bits per pixel (every byte, I-frames included)")
    ax.set_ylabel("PSNR of the sequence against full R_M renders (dB)")
    ax.set_title(f"{name}: rate-distortion, {res['frames']} frames {res['width']}x{res['height']}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{name}_rd.png"), dpi=110)
    plt.close(fig)

    pf = res["perFrame"]
    frames = list(range(len(pf["encodeMs"])))
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(frames, res["fullRenderMs"], label="A: full R_M render", color="black")
    ax.plot(frames, pf["encodeMs"], label="B: encoder (R_I + residual R_M + coding)", color="tab:red")
    ax.plot(frames, pf["decodeMs"], label="C: decoder (from the archive)", color="tab:blue")
    ax.set_xlabel("frame")
    ax.set_ylabel("ms per frame")
    ax.set_title(f"{name}: time per frame (paper's Fig. 9)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{name}_fig9.png"), dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
    axes[0].bar(frames, [100 * f for f in pf["residualFraction"]], color="tab:purple")
    axes[0].set_ylabel("residual %")
    axes[1].bar(frames, [b / 1024 for b in pf["bytes"]],
                color=["tab:orange" if t == "I" else "tab:gray" for t in pf["type"]])
    axes[1].set_ylabel("KiB (orange: I)")
    axes[1].set_yscale("log")
    axes[2].plot(frames, [min(num(p), 60) for p in pf["psnr"]], color="tab:red")
    axes[2].set_ylabel("PSNR dB (I = inf)")
    axes[2].set_xlabel("frame")
    axes[0].set_title(f"{name}: per-frame residual sparsity")
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{name}_sparsity.png"), dpi=110)
    plt.close(fig)

    if "fig6" in res:
        f6 = res["fig6"]
        labels = ["PNG (lossless)", "JPEG q75", "GIF", "ibrac residual"]
        values = [f6["pngBytes"], f6["jpeg75Bytes"], f6["gifBytes"], f6["ibracBytes"]]
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.bar(labels, values, color=["tab:gray", "tab:gray", "tab:gray", "tab:red"])
        ax.set_yscale("log")
        ax.set_ylabel("bytes")
        ax.set_title(f"{name}: one residual image, frame {f6['frame']} (paper's Fig. 6)")
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"{name}_fig6.png"), dpi=110)
        plt.close(fig)


def pareto(points):
    """The points no other point beats on both bits (lower) and PSNR (higher)."""
    front = []
    for p in sorted(points, key=lambda p: p[0]):
        if not front or p[1] > front[-1][1]:
            front.append(p)
    return front


def plot_sweep(out, name, sweep):
    pts = sweep["points"]
    knobs = []
    for p in pts:
        if p["knob"] not in knobs:
            knobs.append(p["knob"])
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    markers = "os^vD<>p*h"
    for i, k in enumerate(knobs):
        ks = [p for p in pts if p["knob"] == k]
        bpp = [p["bitsPerPixel"] for p in ks]
        psnr = [num(p["psnrSequence"]) for p in ks]
        enc = [p["encodeSpeedup"] for p in ks]
        axes[0].plot(bpp, psnr, marker=markers[i % len(markers)], linestyle="-", label=k)
        axes[1].plot(enc, psnr, marker=markers[i % len(markers)], linestyle="-", label=k)
        for p, x, y in zip(ks, bpp, psnr):
            axes[0].annotate(p["value"], (x, y), fontsize=6, xytext=(2, 2), textcoords="offset points")
    both = [(p["bitsPerPixel"], num(p["psnrSequence"])) for p in pts if not math.isnan(num(p["psnrSequence"]))]
    front = pareto(both)
    axes[0].plot([p[0] for p in front], [p[1] for p in front], color="black", linestyle=":",
                 label="Pareto front (bits, PSNR)")
    speed = [(-p["encodeSpeedup"], num(p["psnrSequence"])) for p in pts if not math.isnan(num(p["psnrSequence"]))]
    sfront = pareto(speed)
    axes[1].plot([-p[0] for p in sfront], [p[1] for p in sfront], color="black", linestyle=":",
                 label="Pareto front (speed, PSNR)")
    axes[0].set_xlabel("bits per pixel (archive, I-frames included)")
    axes[1].set_xlabel("encode speed-up over full rendering")
    for a in axes:
        a.set_ylabel("PSNR of the sequence (dB)")
        a.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{name}: speed-accuracy and bits-quality knobs, one at a time from the defaults")
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{name}_sweep.png"), dpi=110)
    plt.close(fig)


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for arg in sys.argv[2:]:
        name, path = arg.split(":", 1)
        if os.path.exists(os.path.join(path, "sweep.json")):
            with open(os.path.join(path, "sweep.json")) as f:
                plot_sweep(out, name, json.load(f))
        if os.path.exists(os.path.join(path, "results.json")):
            with open(os.path.join(path, "results.json")) as f:
                plot_run(out, name, json.load(f))


if __name__ == "__main__":
    main()
