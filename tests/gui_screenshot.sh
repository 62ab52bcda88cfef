#!/usr/bin/env bash
# ibrac-gui as a user starts it, on the bundled sample head: opens, encodes 24 frames, shows a
# predicted frame and saves the window. Fails when the program fails or the picture is blank.
# Usage: gui_screenshot.sh IBRAC_GUI OUT_DIR
set -u
gui=$1
out=$2
mkdir -p "$out"
head=/usr/share/mricron/templates/ch2.nii.gz
rm -f "$out/gui_sample_head.png"
if ! "$gui" "$head" --frames 24 --size 512x512 --frame 9 --screenshot "$out/gui_sample_head.png"; then
  echo "FAIL ibrac-gui exited with an error"; exit 1
fi
# A blank window would compress to almost nothing; the head and the chart do not.
size=$(stat -c %s "$out/gui_sample_head.png")
[ "$size" -gt 100000 ] || { echo "FAIL the screenshot is only $size bytes"; exit 1; }
# A bad file: one line on stderr and a non-zero exit.
if "$gui" /nonexistent.nii --screenshot "$out/bad.png" 2>"$out/bad.err"; then
  echo "FAIL a missing volume was accepted"; exit 1
fi
[ "$(wc -l <"$out/bad.err" | tr -d ' ')" -ge 1 ] && grep -q "^ibrac-gui: " "$out/bad.err" ||
  { echo "FAIL no error line: $(cat "$out/bad.err")"; exit 1; }
echo "ok   $out/gui_sample_head.png ($size bytes); bad input: $(grep '^ibrac-gui' "$out/bad.err")"
