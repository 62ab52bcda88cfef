#!/usr/bin/env bash
# encode, decode (both entry points), info, verify through the real binaries; outputs that must
# not depend on the thread count; damaged archives give one line and exit 1 after the intact
# frames. Usage: archive_cli_test.sh IBRAC IBRAC_DECODE DIR
set -u
ibrac=$1
decode=$2
dir=$3
rm -rf "$dir" && mkdir -p "$dir"
fail=0
check() { if "$@"; then echo "ok   $*" | cut -c1-160; else echo "FAIL $*"; fail=1; fi; }

"$ibrac" phantom head --size 48 --out "$dir/head.nrrd" >/dev/null
check "$ibrac" --threads 1 encode "$dir/head.nrrd" --tf ct-skin --frames 8 --size 64x48 -o "$dir/t1.ibrac" --quiet
check "$ibrac" --threads 2 encode "$dir/head.nrrd" --tf ct-skin --frames 8 --size 64x48 -o "$dir/t2.ibrac" --quiet
check cmp -s "$dir/t1.ibrac" "$dir/t2.ibrac"
check "$decode" "$dir/t1.ibrac" --out "$dir/d1" --threads 1 --quiet
check "$ibrac" --threads 2 decode "$dir/t1.ibrac" --out "$dir/d2" --quiet
for f in "$dir"/d1/*.png; do check cmp -s "$f" "$dir/d2/$(basename "$f")"; done
[ "$(ls "$dir"/d1/*.png | wc -l)" -eq 8 ] || { echo "FAIL decode wrote $(ls "$dir"/d1 | wc -l) frames"; fail=1; }
"$ibrac" info "$dir/t1.ibrac" >"$dir/info.txt" || { echo "FAIL info"; fail=1; }
grep -q "8 frames" "$dir/info.txt" || { echo "FAIL info does not list 8 frames"; fail=1; }
"$ibrac" info "$dir/t1.ibrac" --json >"$dir/info.json" && grep -q '"bitsPerPixel"' "$dir/info.json" ||
  { echo "FAIL info --json"; fail=1; }
# META names the volume's file, not the folders above it (a shared archive must not carry them).
grep -qa '"source":"head.nrrd"' "$dir/t1.ibrac" || { echo "FAIL META does not name head.nrrd"; fail=1; }
grep -qaF "$dir" "$dir/t1.ibrac" && { echo "FAIL the archive carries the local folder"; fail=1; }
# Two references (the default over a known path) and one (--references newest): info names them,
# both decode to the frames in display order, and verify reads them.
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 8 --size 64x48 --iframe-every 4 \
  --iframe-threshold 1 -o "$dir/both.ibrac" --quiet
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 8 --size 64x48 --iframe-every 4 \
  --iframe-threshold 1 --references newest -o "$dir/newest.ibrac" --quiet
"$ibrac" info "$dir/both.ibrac" --json >"$dir/both.json" && grep -q '"references": "0+1"' "$dir/both.json" ||
  { echo "FAIL info does not name two references"; fail=1; }
"$ibrac" info "$dir/newest.ibrac" --json | grep -q '"references": "[0-9]*+' &&
  { echo "FAIL --references newest names two"; fail=1; }
check "$decode" "$dir/both.ibrac" --out "$dir/db" --quiet
[ "$(ls "$dir"/db/frame_000[0-7].png | wc -l)" -eq 8 ] || { echo "FAIL two-reference decode"; fail=1; }
check "$ibrac" verify "$dir/both.ibrac" "$dir/head.nrrd"
"$ibrac" verify "$dir/t1.ibrac" "$dir/head.nrrd" >"$dir/verify.txt" || { echo "FAIL verify"; fail=1; }
tail -1 "$dir/verify.txt" | grep -q "^PSNR against full R_M renders over 8 frames: min" ||
  { echo "FAIL verify's last line: $(tail -1 "$dir/verify.txt")"; fail=1; }
# verify refuses another volume.
"$ibrac" phantom sphere --size 20 --out "$dir/other.nrrd" >/dev/null
if "$ibrac" verify "$dir/t1.ibrac" "$dir/other.nrrd" >/dev/null 2>"$dir/err"; then
  echo "FAIL verify accepted the wrong volume"; fail=1
else
  echo "ok   verify refuses another volume: $(cat "$dir/err")"
fi
# A failed export leaves an existing archive untouched (it writes OUT.partial first).
cp "$dir/t1.ibrac" "$dir/keep.ibrac"
"$ibrac" encode "$dir/head.nrrd" --tf nosuch -o "$dir/keep.ibrac" >/dev/null 2>&1 &&
  { echo "FAIL encode with a bad preset succeeded"; fail=1; }
cmp -s "$dir/t1.ibrac" "$dir/keep.ibrac" && echo "ok   a failed export keeps the existing archive" ||
  { echo "FAIL a failed export damaged the existing archive"; fail=1; }
[ ! -e "$dir/t1.ibrac.partial" ] || { echo "FAIL a finished export left its .partial"; fail=1; }
# An interrupted export: killed midway, the old archive stays and the .partial reads up to its
# last complete frame.
# Killed once the .partial holds a few frames (however long loading takes on a busy machine).
"$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 2000 --size 128x128 \
  -o "$dir/keep.ibrac" --quiet >/dev/null 2>&1 &
pid=$!
for _ in $(seq 600); do
  [ "$(stat -c %s "$dir/keep.ibrac.partial" 2>/dev/null || echo 0)" -gt 100000 ] && break
  sleep 0.1
done
kill -KILL $pid
wait $pid 2>/dev/null
cmp -s "$dir/t1.ibrac" "$dir/keep.ibrac" && echo "ok   an interrupted export keeps the existing archive" ||
  { echo "FAIL an interrupted export replaced the existing archive"; fail=1; }
"$ibrac" info "$dir/keep.ibrac.partial" >"$dir/partial.txt" 2>"$dir/err"
if [ $? -eq 1 ] && grep -q "interrupted" "$dir/err" && [ "$(grep -cE '^ +[0-9]+  [IP] ' "$dir/partial.txt")" -ge 1 ]; then
  echo "ok   the interrupted export's .partial lists $(grep -cE '^ +[0-9]+  [IP] ' "$dir/partial.txt") frames: $(cat "$dir/err")"
else
  echo "FAIL interrupted .partial:"; cat "$dir/err"; fail=1
fi
# A truncated archive: the intact frames are written, then one line and exit 1.
size=$(stat -c %s "$dir/t1.ibrac")
head -c $((size * 2 / 3)) "$dir/t1.ibrac" >"$dir/cut.ibrac"
"$decode" "$dir/cut.ibrac" --out "$dir/dcut" --quiet >/dev/null 2>"$dir/err"
rc=$?
n=$(ls "$dir"/dcut/*.png 2>/dev/null | wc -l)
if [ "$rc" -ne 1 ] || [ "$(wc -l <"$dir/err")" -ne 1 ] || [ "$n" -lt 1 ]; then
  echo "FAIL truncated archive: rc=$rc, $n frames, stderr:"; cat "$dir/err"; fail=1
else
  echo "ok   truncated archive: $n frames written, then: $(cat "$dir/err")"
fi
# Every depth quantum decodes bit-exactly (the header carries it); a bad one is refused.
for q in 0.015625 0.5 1; do
  "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 8 --size 64x48 --depth-quantum $q -o "$dir/q.ibrac" \
    --quiet >/dev/null && "$decode" "$dir/q.ibrac" --out "$dir/dq" --quiet >/dev/null &&
    "$ibrac" info "$dir/q.ibrac" | grep -q "depth quantum $q mm" && echo "ok   depth quantum $q mm: bit-exact" ||
    { echo "FAIL depth quantum $q"; fail=1; }
done
if "$ibrac" encode "$dir/head.nrrd" --depth-quantum 0.3 -o "$dir/bad.ibrac" 2>"$dir/err"; then
  echo "FAIL a depth quantum of 0.3 mm was accepted"; fail=1
else
  grep -q "power of two" "$dir/err" && echo "ok   $(cat "$dir/err")" || { echo "FAIL $(cat "$dir/err")"; fail=1; }
fi
printf 'not an archive' >"$dir/junk.ibrac"
"$decode" "$dir/junk.ibrac" --out "$dir/dj" >/dev/null 2>"$dir/err"
[ $? -eq 1 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && echo "ok   junk: $(cat "$dir/err")" ||
  { echo "FAIL junk archive"; fail=1; }
# The video coding (format v2): encode at two thread counts (same bytes), decode with both entry
# points (same frames, checked against the checksums), info and verify read it.
check "$ibrac" --threads 1 encode "$dir/head.nrrd" --tf ct-skin --frames 8 --degrees 160 --size 64x48 \
  --coding video --anchor-every 3 -o "$dir/v1.ibrac" --quiet
check "$ibrac" --threads 2 encode "$dir/head.nrrd" --tf ct-skin --frames 8 --degrees 160 --size 64x48 \
  --coding video --anchor-every 3 -o "$dir/v2.ibrac" --quiet
check cmp -s "$dir/v1.ibrac" "$dir/v2.ibrac"
check "$decode" "$dir/v1.ibrac" --out "$dir/vd1" --threads 1 --quiet
check "$ibrac" --threads 2 decode "$dir/v1.ibrac" --out "$dir/vd2" --quiet
for f in "$dir"/vd1/*.png; do check cmp -s "$f" "$dir/vd2/$(basename "$f")"; done
[ "$(ls "$dir"/vd1/*.png | wc -l)" -eq 8 ] || { echo "FAIL video decode wrote $(ls "$dir"/vd1 | wc -l) frames"; fail=1; }
"$ibrac" info "$dir/v1.ibrac" --json >"$dir/vinfo.json" && grep -q '"coding": "video"' "$dir/vinfo.json" &&
  grep -q '"type": "W"' "$dir/vinfo.json" || { echo "FAIL info of a video archive"; fail=1; }
"$ibrac" verify "$dir/v1.ibrac" "$dir/head.nrrd" >"$dir/vverify.txt" || { echo "FAIL verify video"; fail=1; }
tail -1 "$dir/vverify.txt" | grep -q "over 8 frames: min [3-9][0-9]" ||
  { echo "FAIL video verify's last line: $(tail -1 "$dir/vverify.txt")"; fail=1; }
# Sides that are not multiples of 8: the warp's injection used to abort inside libaom.
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 6 --degrees 120 --size 61x37 \
  --coding video --anchor-every 3 -o "$dir/vodd.ibrac" --quiet
check "$decode" "$dir/vodd.ibrac" --out "$dir/vodd" --quiet
# A truncated video archive: the intact frames decode, then one line and exit 1.
head -c $(( $(stat -c %s "$dir/v1.ibrac") * 2 / 3 )) "$dir/v1.ibrac" >"$dir/vcut.ibrac"
if "$decode" "$dir/vcut.ibrac" --out "$dir/vcut" --quiet 2>"$dir/vcut.err"; then
  echo "FAIL a truncated video archive decoded without an error"; fail=1
else
  n=$(ls "$dir"/vcut/*.png 2>/dev/null | wc -l)
  [ "$n" -ge 3 ] && [ "$(wc -l <"$dir/vcut.err")" -eq 1 ] && echo "ok   truncated video archive: $n frames, then: $(cat "$dir/vcut.err")" ||
    { echo "FAIL truncated video archive: $n frames, stderr: $(cat "$dir/vcut.err")"; fail=1; }
fi
# A slow path: the look-ahead coding by default (no warp, no depth, frames out late), read by the
# same decoder; --lookahead 0 forces the low-delay coding.
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 10 --degrees 20 --size 64x48 \
  --coding video -o "$dir/vslow.ibrac" --quiet
check "$decode" "$dir/vslow.ibrac" --out "$dir/vslow" --quiet
[ "$(ls "$dir"/vslow/*.png | wc -l)" -eq 10 ] || { echo "FAIL look-ahead archive: $(ls "$dir"/vslow | wc -l) frames"; fail=1; }
"$ibrac" verify "$dir/vslow.ibrac" "$dir/head.nrrd" | tail -1 | grep -q "over 10 frames: min [3-9][0-9]" ||
  { echo "FAIL verify of the look-ahead archive"; fail=1; }
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 10 --degrees 20 --size 64x48 \
  --coding video --lookahead 0 -o "$dir/vslow0.ibrac" --quiet
cmp -s "$dir/vslow.ibrac" "$dir/vslow0.ibrac" && { echo "FAIL --lookahead 0 changed nothing"; fail=1; }
"$ibrac" encode "$dir/head.nrrd" --coding video --quality 64 -o "$dir/bad.ibrac" 2>/dev/null &&
  { echo "FAIL --quality 64 accepted"; fail=1; }
# The cost schedule: with newest references it encodes and decodes; with two references (the
# default over a known path) one line and exit 1.
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 10 --degrees 40 --size 64x48 \
  --references newest --schedule cost --iframe-every 48 -o "$dir/sched.ibrac" --quiet
check "$decode" "$dir/sched.ibrac" --out "$dir/sched" --quiet
"$ibrac" encode "$dir/head.nrrd" --schedule cost -o "$dir/bad.ibrac" 2>"$dir/err"
rc=$?
[ "$rc" -eq 1 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && grep -q "newest reference" "$dir/err" &&
  echo "ok   $(cat "$dir/err")" || { echo "FAIL --schedule cost with two references: rc=$rc $(cat "$dir/err")"; fail=1; }
# Rate control: --bitrate gives the low-delay coding on a slow path too (it differs from the
# look-ahead archive) and decodes; with --lookahead it is one line and exit 1.
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 10 --degrees 20 --size 64x48 \
  --coding video --bitrate 40 -o "$dir/vrate.ibrac" --quiet
check "$decode" "$dir/vrate.ibrac" --out "$dir/vrate" --quiet
cmp -s "$dir/vslow.ibrac" "$dir/vrate.ibrac" && { echo "FAIL --bitrate changed nothing"; fail=1; }
"$ibrac" encode "$dir/head.nrrd" --coding video --bitrate 40 --lookahead 8 -o "$dir/bad.ibrac" 2>"$dir/err"
rc=$?
[ "$rc" -eq 1 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && grep -q "look-ahead" "$dir/err" &&
  echo "ok   $(cat "$dir/err")" || { echo "FAIL --bitrate with --lookahead: rc=$rc $(cat "$dir/err")"; fail=1; }
# The final-image source: the paper's final image coded (it differs from the render source's
# archive) decodes with every checksum; it is the low-delay coding's, so --lookahead 8 is one line.
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 10 --degrees 20 --size 64x48 \
  --coding video --source final-image -o "$dir/vfinal.ibrac" --quiet
check "$decode" "$dir/vfinal.ibrac" --out "$dir/vfinal" --quiet
cmp -s "$dir/vslow0.ibrac" "$dir/vfinal.ibrac" && { echo "FAIL --source final-image changed nothing"; fail=1; }
"$ibrac" verify "$dir/vfinal.ibrac" "$dir/head.nrrd" | tail -1 | grep -q "over 10 frames: min [3-9][0-9]" ||
  { echo "FAIL verify of the final-image archive"; fail=1; }
"$ibrac" encode "$dir/head.nrrd" --coding video --source final-image --lookahead 8 -o "$dir/bad.ibrac" 2>"$dir/err"
rc=$?
[ "$rc" -eq 1 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && grep -q "final-image source" "$dir/err" &&
  echo "ok   $(cat "$dir/err")" || { echo "FAIL --source final-image with --lookahead: rc=$rc $(cat "$dir/err")"; fail=1; }
# The error-bounded video coding: every frame within E of the full render (verify's max error),
# its CORR chunks read by the decoder; with --bitrate or --source final-image one line, exit 1.
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 10 --degrees 200 --size 64x48 \
  --coding video --max-error 6 -o "$dir/vbound.ibrac" --quiet
check "$decode" "$dir/vbound.ibrac" --out "$dir/vbound" --quiet
"$ibrac" verify "$dir/vbound.ibrac" "$dir/head.nrrd" | grep -q "max error [0-6]\b" ||
  { echo "FAIL verify of the error-bounded video archive: $("$ibrac" verify "$dir/vbound.ibrac" "$dir/head.nrrd" | tail -1)"; fail=1; }
# --max-error above 0 without --coding is the video coding (its frames K/A/W); --coding paper
# keeps the paper's error-bounded mode (I/P frames).
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 6 --degrees 120 --size 64x48 \
  --max-error 6 -o "$dir/vdefault.ibrac" --quiet
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 6 --degrees 120 --size 64x48 \
  --max-error 6 --coding paper -o "$dir/pbound.ibrac" --quiet
"$ibrac" info "$dir/vdefault.ibrac" | awk 'NR == 3 {print $2}' | grep -qx K &&
  "$ibrac" info "$dir/pbound.ibrac" | awk 'NR == 3 {print $2}' | grep -qx I &&
  echo "ok   --max-error 6 alone is the video coding, with --coding paper the paper's" ||
  { echo "FAIL the coding --max-error chooses"; fail=1; }
# --max-error 0 alone is the video coding too (AV1 at level 63 under the layer's intra images):
# every decoded frame equals the full render.
check "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 6 --degrees 120 --size 64x48 \
  --max-error 0 -o "$dir/vexact.ibrac" --quiet
check "$decode" "$dir/vexact.ibrac" --out "$dir/vexact" --quiet
"$ibrac" info "$dir/vexact.ibrac" | awk 'NR == 3 {print $2}' | grep -qx K &&
  "$ibrac" verify "$dir/vexact.ibrac" "$dir/head.nrrd" | grep -q "max error 0\b" &&
  echo "ok   --max-error 0 alone is the video coding, every frame exact" ||
  { echo "FAIL --max-error 0: $("$ibrac" verify "$dir/vexact.ibrac" "$dir/head.nrrd" | tail -1)"; fail=1; }
for extra in "--bitrate 40" "--source final-image"; do
  "$ibrac" encode "$dir/head.nrrd" --coding video --max-error 6 $extra -o "$dir/bad.ibrac" 2>"$dir/err"
  rc=$?
  [ "$rc" -eq 1 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && echo "ok   --max-error with $extra: $(cat "$dir/err")" ||
    { echo "FAIL --max-error with $extra: rc=$rc $(cat "$dir/err")"; fail=1; }
done
# Out of space (issue 14): under a file-size limit (RLIMIT_FSIZE: writes fail as on a full disk)
# encode (both codings), decode and render fail in one line with exit 1, the archive already
# under the name is unchanged, and nothing half-written is left under a final name.
one_line_failure() {  # NAME: rc 1, one line naming the reason
  if [ "$rc" -eq 1 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && grep -q "File too large" "$dir/err"; then
    echo "ok   $1: $(cat "$dir/err")"
  else
    echo "FAIL $1: rc=$rc $(cat "$dir/err")"; fail=1
  fi
}
cp "$dir/t1.ibrac" "$dir/keep.ibrac"
for coding in paper video; do
  (ulimit -f 2; exec "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 16 --size 96x64 \
    --coding $coding -o "$dir/keep.ibrac" --quiet) 2>"$dir/err"
  rc=$?
  one_line_failure "encode-$coding-out-of-space"
  check cmp -s "$dir/t1.ibrac" "$dir/keep.ibrac"
  [ ! -e "$dir/keep.ibrac.partial" ] || { echo "FAIL $coding encode left keep.ibrac.partial"; fail=1; }
done
mkdir -p "$dir/full"
(ulimit -f 1; exec "$decode" "$dir/t1.ibrac" --out "$dir/full" --quiet) 2>"$dir/err"
rc=$?
one_line_failure decode-out-of-space
(ulimit -f 1; exec "$ibrac" render "$dir/head.nrrd" --tf ct-skin --frames 2 --size 200x200 \
  --out "$dir/full") >/dev/null 2>"$dir/err"
rc=$?
one_line_failure render-out-of-space
[ -z "$(ls -A "$dir/full")" ] || { echo "FAIL half-written files: $(ls "$dir/full")"; fail=1; }
# Room for the colour but not the depth: OpenEXR's write fails (by exception or at close, which
# only the stream's state reports) and leaves no depth file, whole or partial.
"$ibrac" render "$dir/head.nrrd" --tf ct-skin --frames 1 --size 200x200 --out "$dir/sizes" >/dev/null
png=$(stat -c %s "$dir/sizes/frame_0000.png")
exr=$(stat -c %s "$dir/sizes/frame_0000_depth.exr")
limit=$((png / 1024 + 1))
if [ "$exr" -gt $((limit * 1024)) ]; then
  (ulimit -f $limit; exec "$ibrac" render "$dir/head.nrrd" --tf ct-skin --frames 1 --size 200x200 \
    --out "$dir/full_depth") >/dev/null 2>"$dir/err"
  rc=$?
  one_line_failure render-depth-out-of-space
  [ -f "$dir/full_depth/frame_0000.png" ] && [ "$(ls "$dir/full_depth")" = "frame_0000.png" ] ||
    { echo "FAIL depth out of space left: $(ls "$dir/full_depth")"; fail=1; }
else
  echo "FAIL set-up: the depth file ($exr bytes) fits where the colour ($png) does"; fail=1
fi

exit $fail
