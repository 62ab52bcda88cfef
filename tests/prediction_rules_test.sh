#!/usr/bin/env bash
# DESIGN.md rule 2 on a real volume where the paper's rules lose visible pixels: a 0.5 mm MR
# brain (mricron-data's inia19) at 256x256, 10 degrees a frame. With the paper's rules some
# pixels R_M shows (a channel above 40) become background; with the front rule none, whichever
# connectivity; the rules and the front plane go through a real archive that decodes bit-exactly.
# Usage: prediction_rules_test.sh IBRAC SCRATCH_DIR
set -u
ibrac=$1
dir=$2
vol=/usr/share/mricron/templates/inia19-t1-brain.nii.gz
rm -rf "$dir" && mkdir -p "$dir"
fail=0
for conn in paper surface; do
  for front in off on; do
    tag=$conn-$front
    if ! "$ibrac" simulate "$vol" --frames 6 --degrees 60 --size 256x256 --connectivity $conn \
        --front-rule $front --json "$dir/$tag.json" --archive "$dir/$tag.ibrac" --quiet \
        >"$dir/$tag.txt" 2>&1; then
      echo "FAIL simulate $tag:"; cat "$dir/$tag.txt"; fail=1; continue
    fi
    /usr/bin/python3 - "$dir/$tag.json" "$front" <<'PY' || fail=1
import json, sys
s = json.load(open(sys.argv[1]))["summary"]
lost, front = s["lostToBackgroundTotal"], s["possibleHitsByRule"]["front of the depth"]
ok = (lost == 0 and front > 0) if sys.argv[2] == "on" else (lost > 20 and front == 0)
print(("ok   " if ok else "FAIL ") + f"{sys.argv[1]}: lost {lost}, front-rule share {front:.4f}")
sys.exit(0 if ok else 1)
PY
  done
done
# The archives say which rules they hold: a decoder of the surface-on file needs no option.
"$ibrac" decode "$dir/surface-on.ibrac" --out "$dir/dec" --quiet >/dev/null 2>"$dir/err" ||
  { echo "FAIL decode surface-on:"; cat "$dir/err"; fail=1; }
exit $fail
