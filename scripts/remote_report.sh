#!/usr/bin/env bash
# Regenerates docs/remote.md: the remote-rendering figures of issue 7, measured in one run on the
# sample head (ch2.nii.gz, 512x512, mr-skin) against a real `ibrac serve` on loopback:
#   1. load: 8 concurrent clients for 60 s (bench/remote_load), against 1 client alone first;
#   2. motion-to-photon: one client walking a 120-frame orbit, directly and through the
#      in-process shaped link (2 Mbit/s, 50 ms each way), to the immediate preview and to the
#      exact frame;
#   3. bandwidth: the bytes of that session against H.264 (x264, tune zerolatency) on the same
#      frames at equal PSNR (`ibrac compare --codecs x264-zerolatency`).
# Usage: scripts/remote_report.sh [CLIENTS SECONDS FRAMES]   (about 4 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
clients=${1:-8}
seconds=${2:-60}
frames=${3:-120}
vol=/usr/share/mricron/templates/ch2.nii.gz
out=out/remote
rm -rf "$out" && mkdir -p "$out"
head -c 24 /dev/urandom | base64 >"$out/token"
build/bin/ibrac path orbit --volume "$vol" --frames "$frames" --size 512x512 -o "$out/path.json"
build/bin/ibrac serve "$vol" --listen 127.0.0.1:0 --token-file "$out/token" --max-sessions 16 \
  >"$out/serve.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
port=""
for _ in $(seq 300); do
  port=$(sed -n 's/^listening on 127.0.0.1:\([0-9]*\)$/\1/p' "$out/serve.log")
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { cat "$out/serve.log"; exit 1; }
build/bin/remote_load "127.0.0.1:$port" --token-file "$out/token" --clients "$clients" --seconds "$seconds" \
  --baseline-seconds 10 --json "$out/load.json" | tee "$out/load.log"
build/bin/ibrac connect "127.0.0.1:$port" --token-file "$out/token" --path "$out/path.json" --out "$out/direct" \
  --quiet | tee "$out/direct.log"
build/bin/ibrac connect "127.0.0.1:$port" --token-file "$out/token" --path "$out/path.json" --out "$out/shaped" \
  --shape-mbps 2 --shape-delay-ms 50 --quiet | tee "$out/shaped.log"
kill $server
build/bin/ibrac compare "$vol" --path "$out/path.json" --codecs x264-zerolatency --default-setting-only \
  --x264-zerolatency-crf 8 12 16 20 24 28 --out "$out/cmp" --quiet | tee "$out/cmp.log"
/usr/bin/python3 scripts/remote_report.py "$out" "$frames" >docs/remote.md
echo "wrote docs/remote.md"
