#!/usr/bin/env bash
# Visible-Human scale: a 512x512x1871 int16 CT phantom (about 1 GB) loads and renders at
# 512x512 with peak memory under twice the volume's size. Usage: scale_test.sh IBRAC DIR
set -eu
ibrac=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"
"$ibrac" phantom vhct --out "$dir/vhct.mha"
"$ibrac" path orbit --volume "$dir/vhct.mha" --frames 2 --distance 1.2 --elevation 10 \
  --size 512x512 -o "$dir/p.json"
"$ibrac" render "$dir/vhct.mha" --tf ct-bone --path "$dir/p.json" --no-depth --stats \
  --out "$dir/frames" | tee "$dir/log"
peak=$(sed -n 's/^peak memory \([0-9]*\) MiB; volume \([0-9]*\) MiB.*/\1/p' "$dir/log")
vol=$(sed -n 's/^peak memory \([0-9]*\) MiB; volume \([0-9]*\) MiB.*/\2/p' "$dir/log")
echo "peak ${peak} MiB for a ${vol} MiB volume"
# The encoder and decoder on the same 1 GB volume: predicted frames must decode bit-exactly.
"$ibrac" simulate "$dir/vhct.mha" --tf ct-bone --frames 4 --size 256x256 --iframe-threshold 1 \
  --quiet | tee -a "$dir/log"
rm -f "$dir/vhct.mha" "$dir/vhct.raw"
[ -n "$peak" ] && [ "$vol" -gt 900 ] && [ "$peak" -lt $((2 * vol)) ]
