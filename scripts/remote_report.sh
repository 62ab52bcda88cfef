#!/usr/bin/env bash
# Regenerates docs/remote.md: the remote-rendering figures of issue 7, measured in one run on the
# sample head (ch2.nii.gz, 512x512, mr-skin) against a real `ibrac serve` on loopback:
#   1. load: 8 concurrent clients for 60 s (bench/remote_load), against 1 client alone first;
#   2. motion-to-photon: one client walking a 120-frame orbit, directly and through the
#      in-process shaped link (2 Mbit/s, 50 ms each way), to the immediate preview and to the
#      exact frame;
#   3. bandwidth: the bytes of that session against H.264 (x264, tune zerolatency) and libaom's
#      real-time AV1 on the same frames at equal PSNR (`ibrac compare`);
#   4. the same client against servers in the video coding as the GUI's compact live mode runs
#      it (`--coding video --speed 8`), and with every pixel within 4 (`--max-error 4`): latency,
#      bytes, and the PSNR of the frames received against full renders (`ibrac render`).
# Usage: scripts/remote_report.sh [CLIENTS SECONDS FRAMES]   (about 8 minutes on 2 cores)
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
server=""
trap '[ -z "$server" ] || kill $server 2>/dev/null || true' EXIT
serve() {  # LOG ARGS...: a server on a free loopback port, its port in $port
  local log=$1
  shift
  build/bin/ibrac serve "$vol" --listen 127.0.0.1:0 --token-file "$out/token" "$@" >"$log" 2>&1 &
  server=$!
  port=""
  for _ in $(seq 300); do
    port=$(sed -n 's/^listening on 127.0.0.1:\([0-9]*\)$/\1/p' "$log")
    [ -n "$port" ] && break
    sleep 0.1
  done
  [ -n "$port" ] || { cat "$log"; exit 1; }
}
serve "$out/serve.log" --max-sessions 16
build/bin/remote_load "127.0.0.1:$port" --token-file "$out/token" --clients "$clients" --seconds "$seconds" \
  --baseline-seconds 10 --json "$out/load.json" | tee "$out/load.log"
build/bin/ibrac connect "127.0.0.1:$port" --token-file "$out/token" --path "$out/path.json" --out "$out/direct" \
  --quiet | tee "$out/direct.log"
build/bin/ibrac connect "127.0.0.1:$port" --token-file "$out/token" --path "$out/path.json" --out "$out/shaped" \
  --shape-mbps 2 --shape-delay-ms 50 --quiet | tee "$out/shaped.log"
kill $server
# The video coding's servers: the compact live mode, then with the error bound.
serve "$out/serve_video.log" --coding video --speed 8
build/bin/ibrac connect "127.0.0.1:$port" --token-file "$out/token" --path "$out/path.json" \
  --out "$out/video" --quiet | tee "$out/video.log"
build/bin/ibrac connect "127.0.0.1:$port" --token-file "$out/token" --path "$out/path.json" \
  --out "$out/video_shaped" --shape-mbps 2 --shape-delay-ms 50 --quiet | tee "$out/video_shaped.log"
kill $server
serve "$out/serve_bounded.log" --coding video --speed 8 --max-error 4
build/bin/ibrac connect "127.0.0.1:$port" --token-file "$out/token" --path "$out/path.json" \
  --out "$out/bounded" --quiet | tee "$out/bounded.log"
kill $server
server=""
build/bin/ibrac render "$vol" --path "$out/path.json" --no-depth --out "$out/truth" |
  tail -1 | tee "$out/truth.log"
build/bin/ibrac compare "$vol" --path "$out/path.json" --codecs x264-zerolatency av1-realtime \
  --default-setting-only --x264-zerolatency-crf 8 12 16 20 24 28 32 36 --av1-crf 4 8 16 24 32 40 48 \
  --out "$out/cmp" --quiet | tee "$out/cmp.log"
/usr/bin/python3 scripts/remote_report.py "$out" "$frames" >docs/remote.md
echo "wrote docs/remote.md"
