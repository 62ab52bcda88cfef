#!/usr/bin/env bash
# The comparison harness in a small configuration: its numbers must hold together.
# Usage: compare_test.sh IBRAC SOURCE_DIR SCRATCH_DIR
set -eu
ibrac=$1
src=$2
dir=$3
rm -rf "$dir" && mkdir -p "$dir"
"$ibrac" phantom head --size 48 --out "$dir/head.nrrd" >/dev/null
"$ibrac" compare "$dir/head.nrrd" --tf ct-skin --frames 8 --size 128x128 --x264-crf 23 \
  --x265-crf 28 --x264-zerolatency-crf 23 --rgb-crf 0 8 --av1-crf 40 --svt-crf 44 --video-quality 32 \
  --codecs mpeg1 x264 x265 x264-zerolatency x264-rgb x265-rgb av1 av1-444 av1-realtime svt-av1 \
  svt-av1-lowdelay video video-lowdelay video-stream video-nowarp video-final-image \
  jpeg-ls --jpegls-near 0 4 \
  --out "$dir/cmp" --quiet
/usr/bin/python3 - "$dir/cmp" <<'PY'
import json, math, os, sys
d = sys.argv[1]
r = json.load(open(os.path.join(d, "results.json")))
n = r["frames"]
fail = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok: fail.append(what)
ms = {m["method"]: m for m in r["methods"]}
ib = ms["ibrac"]
check(ib["bytes"] == os.path.getsize(os.path.join(d, "ibrac.ibrac")), "ibrac bytes equal the archive's size")
pf = r["perFrame"]
check(sum(pf["bytes"]) < ib["bytes"] and ib["bytes"] - sum(pf["bytes"]) < 4096 + 17 * n,
      "per-frame chunk bytes add up to the archive minus header, meta and index")
check(all(m.get("bitExact", True) for m in r["methods"] if m["family"] == "ibrac"), "ibrac decodes bit-exactly")
for t, p in zip(pf["type"], pf["psnr"]):
    if t == "I":
        check(p == "inf", "a lossless I-frame has infinite PSNR")
    else:
        check(not isinstance(p, str) and math.isfinite(p) and p > 20, "a predicted frame has finite PSNR")
for m in r["methods"]:
    if m["method"] == "H.264 x264 RGB veryslow crf 0":
        # RGB in, no colour conversion: crf 0 is lossless, which proves the RGB path exact.
        check(m["decodedFrames"] == n and m["psnrMean"] == "inf" and m["maxError"] == 0,
              m["method"] + " is lossless")
    elif m["family"].startswith("ibrac-video"):
        check(m["bitExact"] and m["decodedFrames"] == n and 20 < m["psnrMean"] < 80,
              m["method"] + " decoded from its archive bit-exactly")
        warp = m["family"] != "ibrac-video-nowarp" and m["lookahead"] == 0
        check(m["depthBitsPerPixel"] > 0 if warp else m["depthBitsPerPixel"] == 0,
              m["method"] + " sends depth only with the warp")
        depthBytes = m["depthBitsPerPixel"] * n * r["width"] * r["height"] / 8
        check(m["colourBytes"] > 0 and 0 < m["containerBytes"] < m["bytes"] and
              abs(m["colourBytes"] + m["containerBytes"] + depthBytes - m["bytes"]) < 1e-6,
              m["method"] + " bytes = AV1 units + depth + container")
        if m["family"] != "ibrac-video":
            check(m["lookahead"] == 0, m["method"] + " has no look-ahead")
    elif m["family"] == "jpeg-ls":
        # The error-bounded baseline keeps its bound; NEAR 0 is lossless.
        check(m["decodedFrames"] == n and m["maxError"] <= m["near"], m["method"] + " keeps NEAR")
        check((m["psnrMean"] == "inf") == (m["near"] == 0 or m["maxError"] == 0),
              m["method"] + " is lossless exactly at NEAR 0")
    elif m["family"] != "ibrac":
        check(m["decodedFrames"] == n, m["method"] + " decoded every frame")
        check(isinstance(m["psnrMean"], float) and 15 < m["psnrMean"] < 80, m["method"] + " PSNR finite")
        # a lossy frame's error somewhere; its PSNR bounds it from below: MSE <= maxError^2
        check(m["maxError"] >= 255 / 10 ** (m["psnrMean"] / 20), m["method"] + " max error measured")
    check(abs(m["bitsPerPixel"] - 8 * m["bytes"] / (n * r["width"] * r["height"])) < 1e-9,
          m["method"] + " bits per pixel = 8 bytes / pixels")
f6 = r["fig6"]
check(min(f6["pngBytes"], f6["jpeg75Bytes"], f6["gifBytes"], f6["ibracBytes"]) > 0, "Fig. 6 sizes measured")
check(len(r["fullRenderMs"]) == n and len(pf["decodeMs"]) == n, "Fig. 9 times for every frame")
sys.exit(1 if fail else 0)
PY
# Fig. 6's three still images share one file mode (giflib's own open made the GIF 0600).
modes=$(stat -c %a "$dir"/cmp/fig6_residual.png "$dir"/cmp/fig6_residual.jpg "$dir"/cmp/fig6_residual.gif | sort -u)
[ "$(echo "$modes" | wc -l)" -eq 1 ] || { echo "FAIL Fig. 6 file modes differ: $modes"; exit 1; }
/usr/bin/python3 "$src/scripts/plot_results.py" "$dir/plots" small:"$dir/cmp"
for p in rd fig9 sparsity fig6; do
  [ -s "$dir/plots/small_$p.png" ] || { echo "FAIL no plot $p"; exit 1; }
done
echo "plots written"
# The sweep in miniature: every knob present, every point decoded and measured.
"$ibrac" sweep "$dir/head.nrrd" --tf ct-skin --frames 4 --degrees 8 --size 48x48 --sizes 32 48 \
  --out "$dir/sweep" >/dev/null
/usr/bin/python3 - "$dir/sweep/sweep.json" <<'PY'
import json, sys
pts = json.load(open(sys.argv[1]))["points"]
knobs = {p["knob"] for p in pts}
need = {"concavity threshold", "I-frame every", "I-frame threshold", "hint", "prediction rules", "references", "ray step", "light", "image size"}
missing = need - knobs
print("sweep knobs:", sorted(knobs))
sys.exit(1 if missing or any(p["bytes"] <= 0 or p["encodeSpeedup"] <= 0 for p in pts) else 0)
PY
/usr/bin/python3 "$src/scripts/plot_results.py" "$dir/plots" sweep:"$dir/sweep"
[ -s "$dir/plots/sweep_sweep.png" ] || { echo "FAIL no sweep plot"; exit 1; }
echo "sweep ok"
