#!/usr/bin/env bash
# Remote rendering on loopback: a real server and real clients over TCP. A good client's frames
# equal those of the archive pipeline bit for bit; bad clients (wrong token, garbage, an
# oversized length, a silent one) never stop the good one. Usage: remote_test.sh IBRAC DIR
set -u
ibrac=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"
fail=0
echo "s3cret-token" >"$dir/token"
echo "not-it" >"$dir/wrong"
"$ibrac" phantom head --size 48 --out "$dir/head.nrrd" >/dev/null
"$ibrac" path orbit --volume "$dir/head.nrrd" --frames 12 --degrees 36 --size 64x64 -o "$dir/p.json"
"$ibrac" serve "$dir/head.nrrd" --tf ct-skin --size 64x64 --listen 127.0.0.1:0 \
  --token-file "$dir/token" --timeout 5 >"$dir/serve.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null' EXIT
port=""
for _ in $(seq 100); do
  port=$(sed -n 's/^listening on 127.0.0.1:\([0-9]*\)$/\1/p' "$dir/serve.log")
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { echo "FAIL the server did not start:"; cat "$dir/serve.log"; exit 1; }
echo "server on port $port"

# A silent client holds a session open for the whole test.
exec 3<>"/dev/tcp/127.0.0.1/$port"
# Garbage, and a message claiming 2 GiB.
head -c 5000 /dev/urandom >"/dev/tcp/127.0.0.1/$port" 2>/dev/null
printf 'HELO\xff\xff\xff\x7f' >"/dev/tcp/127.0.0.1/$port" 2>/dev/null

if "$ibrac" connect "127.0.0.1:$port" --token-file "$dir/wrong" --out "$dir/bad" >/dev/null 2>"$dir/err"; then
  echo "FAIL a wrong token was served"; fail=1
else
  grep -q "authentication failed" "$dir/err" && echo "ok   wrong token: $(cat "$dir/err")" ||
    { echo "FAIL wrong token: $(cat "$dir/err")"; fail=1; }
fi
[ ! -e "$dir/bad/frame_0000.png" ] || { echo "FAIL frames without the token"; fail=1; }

if "$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --path "$dir/p.json" --out "$dir/net" \
    --preview >"$dir/connect.log" 2>&1; then
  echo "ok   $(tail -1 "$dir/connect.log")"
else
  echo "FAIL good client:"; cat "$dir/connect.log"; fail=1
fi
# The immediate previews: for every frame after the first I-frame, before its residual arrived.
np=$(ls "$dir"/net/*_preview.png 2>/dev/null | wc -l)
[ "$np" -eq 11 ] && echo "ok   11 immediate previews" || { echo "FAIL $np previews"; fail=1; }
rm -f "$dir"/net/*_preview.png
# The same frames through the archive: bit for bit.
"$ibrac" encode "$dir/head.nrrd" --tf ct-skin --path "$dir/p.json" -o "$dir/a.ibrac" --quiet >/dev/null
"$ibrac" decode "$dir/a.ibrac" --out "$dir/arc" --quiet >/dev/null
n=0
for f in "$dir"/arc/*.png; do
  cmp -s "$f" "$dir/net/$(basename "$f")" || { echo "FAIL $(basename "$f") differs between network and archive"; fail=1; }
  n=$((n + 1))
done
[ "$n" -eq 12 ] && echo "ok   12 frames over the network equal the archive's" || { echo "FAIL $n frames"; fail=1; }
kill -0 $server 2>/dev/null && echo "ok   the server survived every bad client" || { echo "FAIL the server died"; fail=1; }
exec 3>&-
exit $fail
