#!/usr/bin/env bash
# Soak (issue 14): a real `ibrac serve` on loopback for SECONDS with good clients connecting,
# moving along random orbits and leaving at random (bench/remote_soak), and misbehaving ones in
# a loop beside them: tests/bad_clients.py's cases (wrong version, a slow sender, half a message,
# a disconnect mid-frame, a NaN pose), random bytes, a 2 GiB length claim, silent connections.
# Per window: frames, sessions, p50/p99 latency, errors of good clients (must be 0), the
# server's resident memory and open descriptors. Exits 1 on any error, a misbehaving case the
# server did not answer as specified, or a server that died.
# Usage: scripts/soak.sh [SECONDS [WINDOW_SECONDS [OUT_DIR]]]   (default 1800 300 out/soak)
# VOLUME=FILE SIZE=WxH: what to serve (default a 96^3 head phantom at 128x128); BIN: binaries.
set -uo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-1800}
window=${2:-300}
out=${3:-out/soak}
bin=${BIN:-build/bin}
here=$PWD
mkdir -p "$out"
volume=${VOLUME:-}
if [ -z "$volume" ]; then
  volume="$out/head.nrrd"
  "$bin/ibrac" phantom head --size 96 --out "$volume" >/dev/null || exit 1
fi
printf 'soak-token-of-sixteen-chars-or-more\n' >"$out/token" && chmod 600 "$out/token"
"$bin/ibrac" serve "$volume" --size "${SIZE:-128x128}" --listen 127.0.0.1:0 \
  --token-file "$out/token" --timeout 5 >"$out/serve.log" 2>&1 &
server=$!
bad=""
trap 'kill $server $bad 2>/dev/null' EXIT
port=""
for _ in $(seq 300); do
  port=$(sed -n 's/^listening on 127.0.0.1:\([0-9]*\).*$/\1/p' "$out/serve.log")
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { echo "FAIL the server did not start: $(cat "$out/serve.log")"; exit 1; }

# The misbehaving clients, one after another until the end (each case checks the server's answer).
misbehave() {
  local end=$((SECONDS + seconds)) n=0
  local cases=(wrong-version half-message disconnect-mid-frame bad-pose slow-sender)
  while [ $SECONDS -lt $end ]; do
    case $((n % 8)) in
      5) head -c 3000 /dev/urandom >"/dev/tcp/127.0.0.1/$port" 2>/dev/null ;;
      6) printf 'HELO\xff\xff\xff\x7f' >"/dev/tcp/127.0.0.1/$port" 2>/dev/null ;;
      7) (exec 3<>"/dev/tcp/127.0.0.1/$port" && sleep 2) 2>/dev/null ;;
      *) timeout 30 /usr/bin/python3 "$here/tests/bad_clients.py" "$port" "$out/token" \
           "${cases[$((n % 8 % 5))]}" || echo "FAIL ${cases[$((n % 8 % 5))]} (exit $?)" ;;
    esac
    n=$((n + 1))
    sleep 0.2
  done
  echo "misbehaving clients run: $n"
}
misbehave >"$out/bad.log" 2>&1 &
bad=$!

"$bin/remote_soak" "127.0.0.1:$port" --token-file "$out/token" --server-pid "$server" \
  --clients "${CLIENTS:-4}" --seconds "$seconds" --window "$window" --json "$out/soak.json" |
  tee "$out/soak.txt"
rc=${PIPESTATUS[0]}
wait $bad
bad=""
tail -1 "$out/bad.log"
if grep -q FAIL "$out/bad.log"; then
  echo "FAIL misbehaving cases: $(grep -c FAIL "$out/bad.log")"; grep FAIL "$out/bad.log" | head -3
  rc=1
fi
kill -0 $server 2>/dev/null || { echo "FAIL the server died: $(tail -2 "$out/serve.log")"; rc=1; }
# Every client is gone: the server holds the descriptors it started with (a second to notice).
start_fds=$(sed -n 's/.*"startDescriptors": \([0-9]*\).*/\1/p' "$out/soak.json")
for _ in $(seq 20); do
  fds=$(ls "/proc/$server/fd" 2>/dev/null | wc -l)
  [ "$fds" -le "${start_fds:-0}" ] && break
  sleep 0.1
done
echo "server descriptors after the clients left: $fds (at the start: $start_fds)"
[ "$fds" -le "${start_fds:-0}" ] || { echo "FAIL descriptors leaked: $start_fds -> $fds"; rc=1; }
exit $rc
