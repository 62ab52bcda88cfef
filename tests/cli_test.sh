#!/usr/bin/env bash
# The ibrac command line on good and bad input: every error is one line on stderr and a
# non-zero exit, never a crash. Usage: cli_test.sh IBRAC SCRATCH_DIR
set -u
ibrac=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"
fail=0

expect_error() {  # expect_error NAME ARGS... : exit 1 or 2, one stderr line, no core
  local name=$1
  shift
  "$ibrac" "$@" >"$dir/out" 2>"$dir/err"
  local rc=$?
  local lines
  lines=$(wc -l <"$dir/err")
  if { [ "$rc" -ne 1 ] && [ "$rc" -ne 2 ]; } || { [ "$rc" -eq 1 ] && [ "$lines" -ne 1 ]; }; then
    echo "FAIL $name: rc=$rc, $lines stderr lines:"
    cat "$dir/err"
    fail=1
  else
    echo "ok   $name: $(head -c 200 "$dir/err")"
  fi
}

expect_ok() {
  local name=$1
  shift
  if ! "$ibrac" "$@" >"$dir/out" 2>"$dir/err"; then
    echo "FAIL $name"
    cat "$dir/err"
    fail=1
  else
    echo "ok   $name"
  fi
}

# DICOM written by tests/make_dicom.py (issue 14). RT Dose: one frame without Number of Frames makes GDCM assert while ITK
# probes it: read in a child process, it is one line and exit 1, never an abort, in every command
# that reads volumes; a dose grid of five frames loads with the Grid Frame Offset Vector's spacing.
/usr/bin/python3 "$(dirname "$0")/make_dicom.py" "$dir/rtdose" || { echo "FAIL make_dicom.py"; fail=1; }
expect_error rtdose-one-frame info "$dir/rtdose/rtdose_one_frame.dcm"
grep -q "refused" "$dir/err" || { echo "FAIL the RT Dose refusal does not say so"; fail=1; }
expect_error rtdose-one-frame-render render "$dir/rtdose/rtdose_one_frame.dcm" --frames 1 --out "$dir/rd"
printf 'a-token-of-sixteen-chars-or-more\n' >"$dir/token" && chmod 600 "$dir/token"
timeout 60 "$ibrac" serve "$dir/rtdose/rtdose_one_frame.dcm" --listen 127.0.0.1:0 --token-file "$dir/token" \
  >/dev/null 2>"$dir/err"
rc=$?
[ "$rc" -eq 1 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && grep -q refused "$dir/err" &&
  echo "ok   rtdose-one-frame-serve: $(cat "$dir/err")" ||
  { echo "FAIL serve on the RT Dose: rc=$rc $(cat "$dir/err")"; fail=1; }
expect_ok rtdose-grid info "$dir/rtdose/rtdose_grid.dcm"
grep -q "6 x 8 x 5" "$dir/out" && grep -q "2 x 2.5 x 3 mm" "$dir/out" ||
  { echo "FAIL RT Dose grid geometry: $(head -3 "$dir/out" | tr '\n' ' ')"; fail=1; }
# CT series whose slices ITK would stack into a silently wrong grid are refused in one line; a
# gantry tilt keeps its slice positions (a sheared grid; the file holds 6 digits, so 15 degrees
# within 1e-4); an enhanced MR's frames are one volume.
expect_error series-missing-slice info "$dir/rtdose/series_missing"
grep -q "missing slice" "$dir/err" || { echo "FAIL no missing slice named: $(cat "$dir/err")"; fail=1; }
expect_error series-uneven info "$dir/rtdose/series_uneven"
grep -q "uneven slice spacing" "$dir/err" || { echo "FAIL uneven spacing: $(cat "$dir/err")"; fail=1; }
expect_error series-two-at-one-position info "$dir/rtdose/series_duplicate"
expect_error series-orientations info "$dir/rtdose/series_orientations"
expect_ok series-regular info "$dir/rtdose/series_regular"
grep -q "6 x 8 x 6" "$dir/out" && grep -q "1.25 x 1.5 x 2.5 mm" "$dir/out" && ! grep -q sheared "$dir/out" ||
  { echo "FAIL regular series geometry: $(head -4 "$dir/out" | tr '\n' ' ')"; fail=1; }
expect_ok series-gantry-tilt info "$dir/rtdose/series_tilt" --json
/usr/bin/python3 - "$dir/out" <<'PY' || { echo "FAIL tilted series geometry: $(tr -d '\n ' <"$dir/out")"; fail=1; }
import json, sys
j = json.load(open(sys.argv[1]))
axis = [row[2] for row in j["direction"]]
assert abs(j["shearDegrees"] - 15) < 1e-4 and abs(axis[2] - 1) < 1e-9, j
assert abs(j["spacing"][2] - 2.5) < 1e-9 and j["origin"] == [-10, -20, 30], j
PY
expect_ok series-gantry-tilt-render render "$dir/rtdose/series_tilt" --frames 1 --size 32x32 --out "$dir/tilt"
expect_ok enhanced-mr info "$dir/rtdose/enhanced_mr.dcm"
grep -q "6 x 8 x 4" "$dir/out" && grep -q "1.25 x 1.5 x 3 mm" "$dir/out" && grep -q "(-10, -20, 30)" "$dir/out" ||
  { echo "FAIL enhanced MR geometry: $(head -4 "$dir/out" | tr '\n' ' ')"; fail=1; }
printf 'not a volume\n' >"$dir/text.nii"
head -c 3000 /dev/urandom >"$dir/random.nrrd"
expect_error missing-file info "$dir/none.nii.gz"
expect_error not-a-volume info "$dir/text.nii"
expect_error random-bytes info "$dir/random.nrrd"
expect_error unknown-preset render "$dir/none.nii.gz" --tf nosuch --out "$dir/r"
expect_error bad-size path orbit --size 0x5
expect_error unknown-subcommand frobnicate

expect_ok phantom phantom head --size 40 --out "$dir/head.nrrd"
expect_ok info info "$dir/head.nrrd" --json
grep -q '"dims"' "$dir/out" || { echo "FAIL info --json prints no dims"; fail=1; }
expect_ok path path orbit --volume "$dir/head.nrrd" --frames 3 --size 32x24 -o "$dir/p.json"
expect_ok render render "$dir/head.nrrd" --tf ct-bone --path "$dir/p.json" --out "$dir/r"
[ -f "$dir/r/frame_0002.png" ] && [ -f "$dir/r/frame_0002_depth.exr" ] ||
  { echo "FAIL render wrote no frames"; fail=1; }
# The depth file as another reader (OpenImageIO's iinfo) sees it: one float channel Z.
iinfo -v "$dir/r/frame_0002_depth.exr" | grep -qE "32 x +24, 1 channel, float openexr" &&
  iinfo -v "$dir/r/frame_0002_depth.exr" | grep -q "channel list: Z" ||
  { echo "FAIL the depth EXR: $(iinfo -v "$dir/r/frame_0002_depth.exr" | head -2)"; fail=1; }
expect_error bad-light render "$dir/head.nrrd" --light sideways --out "$dir/r"
printf '{"frames": [{"eye": [0,0,0], "target": [0,0,0]}]}' >"$dir/bad.json"
expect_error degenerate-path render "$dir/head.nrrd" --path "$dir/bad.json" --out "$dir/r"
printf '{"opacity": [[0, 3]]}' >"$dir/bad_tf.json"
expect_error bad-tf render "$dir/head.nrrd" --tf "$dir/bad_tf.json" --out "$dir/r"
expect_ok tf-save tf ct-bone -o "$dir/bone.json"
expect_ok tf-load render "$dir/head.nrrd" --tf "$dir/bone.json" --path "$dir/p.json" --out "$dir/r2"
cmp -s "$dir/r/frame_0001.png" "$dir/r2/frame_0001.png" ||
  { echo "FAIL a saved preset renders differently from the preset"; fail=1; }
# Output is independent of the thread count.
expect_ok threads1 --threads 1 render "$dir/head.nrrd" --tf ct-bone --path "$dir/p.json" --out "$dir/t1"
expect_ok threads2 --threads 2 render "$dir/head.nrrd" --tf ct-bone --path "$dir/p.json" --out "$dir/t2"
# PNG bytes must match; EXR files may order their compressed chunks differently (OpenEXR's own
# threads), so their pixels are compared exactly instead.
for f in "$dir"/t1/*.png; do
  cmp -s "$f" "$dir/t2/$(basename "$f")" || { echo "FAIL $f differs by thread count"; fail=1; }
done
for f in "$dir"/t1/*.exr; do
  idiff -q -fail 0 -failpercent 0 -warn 0 "$f" "$dir/t2/$(basename "$f")" >/dev/null ||
    { echo "FAIL $f pixels differ by thread count"; fail=1; }
done
# Surfaces (issue 17): bad meshes, colours and values are one line; a label map and an
# isosurface render with the volume and go through encode and decode like the volume alone.
printf 'solid t\nendsolid t\n' >"$dir/empty.stl"
printf 'not a mesh' >"$dir/junk.obj"
expect_error surface-missing render "$dir/head.nrrd" --frames 1 --surface "$dir/none.stl" --out "$dir/s0"
expect_error surface-empty render "$dir/head.nrrd" --frames 1 --surface "$dir/empty.stl" --out "$dir/s0"
expect_error surface-junk render "$dir/head.nrrd" --frames 1 --surface "$dir/junk.obj" --out "$dir/s0"
# VTK's OBJ reader crashes on this file (mesh_fuzz found it; its vertices are sound, a normal line
# is not): the child reader dies, ibrac says so.
src=$(cd "$(dirname "$0")" && pwd)
expect_error surface-crashing-reader render "$dir/head.nrrd" --frames 1 \
  --surface "$src/fuzz/corpus/mesh/crash_obj_reader.obj" --out "$dir/s0"
grep -q "crashed" "$dir/err" || { echo "FAIL the crashing mesh reader is not named"; fail=1; }
expect_error surface-colour render "$dir/head.nrrd" --frames 1 --surface "$dir/empty.stl:mauve" --out "$dir/s0"
expect_error isosurface-outside render "$dir/head.nrrd" --frames 1 --isosurface 1e9 --out "$dir/s0"
expect_error labels-too-many render "$dir/head.nrrd" --frames 1 --labels "$dir/head.nrrd" --out "$dir/s0"
expect_ok phantom-labels phantom notch --size 40 --out "$dir/labels.nrrd"  # one label: 200
expect_ok surface-render render "$dir/head.nrrd" --frames 2 --size 64x64 --labels "$dir/labels.nrrd" \
  --isosurface 200 --out "$dir/s1"
grep -q "surfaces: 2 with" "$dir/out" || { echo "FAIL surface-render names its surfaces"; cat "$dir/out"; fail=1; }
# One surface hidden, one coloured; a bad index or colour is refused.
expect_ok surface-hide render "$dir/head.nrrd" --frames 2 --size 64x64 --labels "$dir/labels.nrrd" \
  --isosurface 200 --hide-surface 0 --surface-colour 1:#00ff00 --out "$dir/s3"
grep -q "surfaces: 1 with" "$dir/out" || { echo "FAIL --hide-surface left both"; cat "$dir/out"; fail=1; }
expect_error surface-hide-missing render "$dir/head.nrrd" --frames 1 --isosurface 200 \
  --hide-surface 3 --out "$dir/s0"
expect_error surface-colour-missing render "$dir/head.nrrd" --frames 1 --isosurface 200 \
  --surface-colour 4:red --out "$dir/s0"
expect_error surface-colour-bad render "$dir/head.nrrd" --frames 1 --isosurface 200 \
  --surface-colour x:red --out "$dir/s0"
expect_error surface-colour-no-colour render "$dir/head.nrrd" --frames 1 --isosurface 200 \
  --surface-colour 0 --out "$dir/s0"
"$ibrac" render "$dir/head.nrrd" --frames 2 --size 64x64 --out "$dir/s2" >/dev/null 2>&1
cmp -s "$dir/s1/frame_0001.png" "$dir/s2/frame_0001.png" &&
  { echo "FAIL the surfaces changed nothing"; fail=1; }
expect_ok surface-encode encode "$dir/head.nrrd" --frames 6 --size 64x64 --isosurface 200 -o "$dir/s.ibrac"
expect_ok surface-verify verify "$dir/s.ibrac" "$dir/head.nrrd"
exit $fail
