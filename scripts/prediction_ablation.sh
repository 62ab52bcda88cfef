#!/usr/bin/env bash
# R_I's rules and references, one by one and together (docs/prediction.md, "Rules measured"):
# the paper's literal rules with one reference, + the front rule, + the surface connectivity
# test, both rules, two references alone, and all three (the default), on five
# paths: ch2 orbit (3 degrees a frame) and zoom at 512x512, the orbit at 256x256, ch2better
# (0.5 mm) at 192x160 turning 90 degrees in 24 frames, and inia19 (a 0.5 mm brain) at 512x512
# with 10 degrees a frame. About 40 minutes on 2 cores. Prints a markdown table.
# Usage: scripts/prediction_ablation.sh [OUT_DIR [CONFIG...]]   (CONFIG: paper, front, surface,
# both, paper+2refs, all; default every one; results already in OUT_DIR are kept)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/prediction-ablation}
mkdir -p "$out"
shift $(($# > 0 ? 1 : 0))
wanted=" ${*:-paper front surface both paper+2refs all} "
# A copy of the binary: rebuilding while this runs must not change or break it.
ibrac="$out/ibrac"
cp build/bin/ibrac "$ibrac"
t=/usr/share/mricron/templates
paths=(
  "ch2-orbit-512|$t/ch2.nii.gz --frames 120"
  "ch2-zoom-512|$t/ch2.nii.gz --generator zoom --frames 60"
  "ch2-orbit-256|$t/ch2.nii.gz --frames 120 --size 256x256"
  "ch2better-turn90-192x160|$t/ch2better.nii.gz --frames 24 --degrees 90 --size 192x160"
  "inia19-10deg-512|$t/inia19-t1-brain.nii.gz --frames 36"
)
one="--references newest"
rules=("paper|--connectivity paper --front-rule off $one"
  "front|--connectivity paper --front-rule on $one"
  "surface|--connectivity surface --front-rule off $one"
  "both|--connectivity surface --front-rule on $one"
  "paper+2refs|--connectivity paper --front-rule off --references both"
  "all|--connectivity surface --front-rule on --references both")
for p in "${paths[@]}"; do
  for r in "${rules[@]}"; do
    [[ $wanted == *" ${r%%|*} "* ]] || continue
    # shellcheck disable=SC2086
    [ -f "$out/${p%%|*}.${r%%|*}.json" ] && continue  # measured already
    "$ibrac" simulate ${p#*|} ${r#*|} --quiet --json "$out/${p%%|*}.${r%%|*}.json" >/dev/null
  done
done
/usr/bin/python3 - "$out" <<'PY'
import glob, json, os, sys
rows = {}
for f in sorted(glob.glob(os.path.join(sys.argv[1], "*.json"))):
    path, rule = os.path.basename(f)[:-5].rsplit(".", 1)
    s = json.load(open(f))["summary"]
    rows.setdefault(path, {})[rule] = s
print("| path | rules | predicted / frames | residual % | guard % | PSNR mean / min dB | preview PSNR mean / min dB | lost px (max/frame) | encode x (all) | decode x |")
print("|---|---|---|---|---|---|---|---|---|---|")
for path, by in rows.items():
    for rule in ("paper", "front", "surface", "both", "paper+2refs", "all"):
        s = by.get(rule)
        if not s: continue
        g = s["possibleHitsByRule"]["silhouette guard"]
        print(f"| {path} | {rule} | {s['predictedFrames']} / {s['frames']} | {100*s['meanResidualFraction']:.2f} | {100*g:.2f} | "
              f"{s['psnrMean']:.2f} / {s['psnrMin']:.2f} | {s['previewPsnrMean']:.2f} / {s['previewPsnrMin']:.2f} | {s['lostToBackgroundTotal']} ({s['lostToBackgroundMax']}) | "
              f"{s['encodeSpeedup']:.2f} | {s['decodeSpeedupPredicted']:.2f} |")
PY
