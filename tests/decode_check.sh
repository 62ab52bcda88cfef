#!/usr/bin/env bash
# Encodes sequences with ibrac (the encoder), then decodes them with three builds of the decoder
# side (project flags, -O0, -O3 -march=native): all must match the encoder's checksums.
# Usage: decode_check.sh IBRAC DIR DECODER...
set -eu
ibrac=$1
dir=$2
shift 2
rm -rf "$dir" && mkdir -p "$dir"
"$ibrac" phantom head --size 64 --out "$dir/head.nrrd" >/dev/null
"$ibrac" simulate "$dir/head.nrrd" --tf ct-skin --frames 10 --size 128x96 --iframe-every 5 \
  --iframe-threshold 1 --quiet --dump "$dir/orbit.raw"
"$ibrac" simulate "$dir/head.nrrd" --tf ct-bone --generator zoom --frames 6 --size 96x96 \
  --iframe-every 6 --iframe-threshold 1 --quiet --dump "$dir/zoom.raw"
ch2=/usr/share/mricron/templates/ch2.nii.gz
if [ -f "$ch2" ]; then
  "$ibrac" simulate "$ch2" --frames 6 --size 160x160 --iframe-threshold 1 --quiet --dump "$dir/ch2.raw"
fi
# The video coding: AV1 with R_I's warp (predicted references, lossy depth), a fast orbit, with
# the warp's likely rules (the default) and its exact ones.
"$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 10 --degrees 120 --size 128x96 \
  --coding video --anchor-every 4 --quiet -o "$dir/video.ibrac" >/dev/null
"$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 10 --degrees 120 --size 128x96 \
  --coding video --anchor-every 4 --warp-rules exact --quiet -o "$dir/video_exact.ibrac" >/dev/null
# The error-bounded video coding: its CORR chunks applied alike by every build.
"$ibrac" encode "$dir/head.nrrd" --tf ct-skin --frames 10 --degrees 120 --size 128x96 \
  --coding video --max-error 6 --quiet -o "$dir/video_bounded.ibrac" >/dev/null
# Surfaces (issue 17): the paper coding with object ids in its I-frames (an isosurface of the
# volume and a triangle through the head, half transparent), so R_I's id test decodes alike.
printf 'solid t\nfacet normal 0 0 1\nouter loop\nvertex -150 -150 10\nvertex 150 -150 10\nvertex 0 150 10\nendloop\nendfacet\nendsolid t\n' \
  >"$dir/triangle.stl"
"$ibrac" encode "$dir/head.nrrd" --tf ct-bone --frames 8 --degrees 80 --size 96x96 \
  --isosurface 500 --surface "$dir/triangle.stl:#40a0ff@0.5" --quiet -o "$dir/surfaces.ibrac" >/dev/null
for decoder in "$@"; do
  for seq in "$dir"/*.raw "$dir"/*.ibrac; do
    echo "$(basename "$decoder") $(basename "$seq"): $("$decoder" "$seq")"
  done
done
