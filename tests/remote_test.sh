#!/usr/bin/env bash
# Remote rendering on loopback: a real server and real clients over TCP and TLS. A good client's
# frames equal those of the archive pipeline bit for bit, also through a shaped link and over
# TLS; bad clients (wrong token, wrong version, garbage, an oversized length, a silent one, a
# slow sender, a disconnect mid-frame, half a message, a NaN pose) never stop the good one.
# Also a short run of the load benchmark (zero errors required).
# Usage: remote_test.sh IBRAC DIR [REMOTE_LOAD]
set -u
ibrac=$1
dir=$2
load=${3:-}
rm -rf "$dir" && mkdir -p "$dir"
fail=0
echo "s3cret-token" >"$dir/token"
echo "not-it" >"$dir/wrong"
"$ibrac" phantom head --size 48 --out "$dir/head.nrrd" >/dev/null
"$ibrac" phantom sphere --size 48 --out "$dir/sphere.nrrd" >/dev/null
"$ibrac" path orbit --volume "$dir/head.nrrd" --frames 12 --degrees 36 --size 64x64 -o "$dir/p.json"
"$ibrac" serve "$dir/head.nrrd" "$dir/sphere.nrrd" --tf ct-skin --size 64x64 --listen 127.0.0.1:0 \
  --token-file "$dir/token" --timeout 5 >"$dir/serve.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null' EXIT
# The port a server prints in LOG ("listening on 127.0.0.1:PORT[ (TLS)]"), within 10 s.
wait_port() {
  local p=""
  for _ in $(seq 100); do
    p=$(sed -n 's/^listening on 127.0.0.1:\([0-9]*\).*$/\1/p' "$1")
    [ -n "$p" ] && break
    sleep 0.1
  done
  [ -n "$p" ] || { echo "FAIL the server did not start:" >&2; cat "$1" >&2; exit 1; }
  echo "$p"
}
port=$(wait_port "$dir/serve.log") || exit 1
echo "server on port $port"

# A silent client holds a session open for the whole test.
exec 3<>"/dev/tcp/127.0.0.1/$port"
# Garbage, and a message claiming 2 GiB.
head -c 5000 /dev/urandom >"/dev/tcp/127.0.0.1/$port" 2>/dev/null
printf 'HELO\xff\xff\xff\x7f' >"/dev/tcp/127.0.0.1/$port" 2>/dev/null
# The misbehaving clients of bad_clients.py, all at once, while the good client below runs.
here=$(dirname "$0")
pids=()
for c in wrong-version slow-sender half-message disconnect-mid-frame bad-pose; do
  /usr/bin/python3 "$here/bad_clients.py" "$port" "$dir/token" $c >"$dir/bad_$c.log" 2>&1 &
  pids+=($!)
done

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
for pid in "${pids[@]}"; do wait "$pid" || fail=1; done
cat "$dir"/bad_*.log
grep -q FAIL "$dir"/bad_*.log && fail=1
# The immediate previews: for every frame after the first I-frame, before its residual arrived.
np=$(ls "$dir"/net/*_preview.png 2>/dev/null | wc -l)
[ "$np" -eq 11 ] && echo "ok   11 immediate previews" || { echo "FAIL $np previews"; fail=1; }
rm -f "$dir"/net/*_preview.png
# The same frames through the archive: bit for bit.
# A live session predicts from the newest I-frame (the next pose is unknown): the archive
# that must match it is encoded so (the export's default predicts from both neighbours).
"$ibrac" encode "$dir/head.nrrd" --tf ct-skin --path "$dir/p.json" --references newest -o "$dir/a.ibrac" --quiet >/dev/null
"$ibrac" decode "$dir/a.ibrac" --out "$dir/arc" --quiet >/dev/null
n=0
for f in "$dir"/arc/*.png; do
  cmp -s "$f" "$dir/net/$(basename "$f")" || { echo "FAIL $(basename "$f") differs between network and archive"; fail=1; }
  n=$((n + 1))
done
[ "$n" -eq 12 ] && echo "ok   12 frames over the network equal the archive's" || { echo "FAIL $n frames"; fail=1; }
# Every thread of the server (main, the silent client's session, any TBB worker) runs 10 below
# this shell's priority (--nice's default), so that its renders yield the cores to a viewer on the
# same machine.
want=$(( $(nice) + 10 > 19 ? 19 : $(nice) + 10 ))
niceness=$(for t in /proc/$server/task/*/stat; do sed 's/.*) //' "$t" | awk '{print $17}'; done | sort -u | tr '\n' ' ')
threads=$(ls /proc/$server/task | wc -l)
[ "$niceness" = "$want " ] && [ "$threads" -ge 2 ] && echo "ok   the server's $threads threads at niceness $want" ||
  { echo "FAIL the server's $threads threads at niceness $niceness, not $want"; fail=1; }
kill -0 $server 2>/dev/null && echo "ok   the server survived every bad client" || { echo "FAIL the server died"; fail=1; }

if [ -n "$load" ]; then
  if "$load" "127.0.0.1:$port" --token-file "$dir/token" --clients 3 --seconds 2 --baseline-seconds 1 \
      --json "$dir/load.json" >"$dir/load.log" 2>&1 && grep -q '"errors": 0' "$dir/load.json"; then
    echo "ok   load: $(tail -1 "$dir/load.log")"
  else
    echo "FAIL load benchmark:"; cat "$dir/load.log"; fail=1
  fi
fi

# The server's second volume, and one it does not have.
"$ibrac" encode "$dir/sphere.nrrd" --tf ct-skin --path "$dir/p.json" --references newest -o "$dir/s.ibrac" --quiet >/dev/null
"$ibrac" decode "$dir/s.ibrac" --out "$dir/sarc" --quiet >/dev/null
if "$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --volume 1 --path "$dir/p.json" --out "$dir/snet" \
    --quiet >"$dir/s.log" 2>&1; then
  same=1
  for f in "$dir"/sarc/*.png; do cmp -s "$f" "$dir/snet/$(basename "$f")" || same=0; done
  [ $same -eq 1 ] && ! cmp -s "$dir/sarc/frame_0003.png" "$dir/arc/frame_0003.png" &&
    echo "ok   volume 1 (the sphere) over the network equals its archive" ||
    { echo "FAIL volume 1 frames differ from the sphere's archive"; fail=1; }
else
  echo "FAIL volume 1:"; cat "$dir/s.log"; fail=1
fi
if "$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --volume 5 --out "$dir/v5" >/dev/null 2>"$dir/err"; then
  echo "FAIL a volume the server does not have was served"; fail=1
else
  grep -q "no volume 5" "$dir/err" && echo "ok   $(cat "$dir/err")" || { echo "FAIL volume 5: $(cat "$dir/err")"; fail=1; }
fi

# Through a shaped link (2 Mbit/s, 50 ms each way): the same frames, and no exact frame sooner
# than the round trip.
if "$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --path "$dir/p.json" --out "$dir/shaped" \
    --shape-mbps 2 --shape-delay-ms 50 --quiet >"$dir/shaped.log" 2>&1; then
  p50=$(sed -n 's/.*p50 \([0-9.]*\),.*/\1/p' "$dir/shaped.log")
  awk -v p="$p50" 'BEGIN { exit !(p >= 100) }' && echo "ok   shaped link: $(cat "$dir/shaped.log")" ||
    { echo "FAIL shaped link answered in $p50 ms, under the 100 ms round trip"; fail=1; }
  for f in "$dir"/arc/*.png; do
    cmp -s "$f" "$dir/shaped/$(basename "$f")" || { echo "FAIL shaped $(basename "$f") differs"; fail=1; }
  done
else
  echo "FAIL shaped client:"; cat "$dir/shaped.log"; fail=1
fi

# Interactive: commands on standard input; an unknown one is refused and the session goes on.
printf 'orbit 10\ntilt 5\nbogus\nzoom 1.2\niframe\nquit\n' |
  "$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --interactive --out "$dir/inter" \
  >"$dir/inter.log" 2>"$dir/inter.err"
if grep -q "^5 frames" "$dir/inter.log" && grep -q "unknown command 'bogus'" "$dir/inter.err" &&
   [ -s "$dir/inter/view.png" ] && [ -s "$dir/inter/view_preview.png" ] && grep -q "^view  I" <(tail -2 "$dir/inter.log"); then
  echo "ok   interactive: $(tail -1 "$dir/inter.log")"
else
  echo "FAIL interactive:"; cat "$dir/inter.log" "$dir/inter.err"; fail=1
fi

# TLS with a certificate made here; a client that trusts another one, and a plain one, fail.
openssl req -x509 -newkey rsa:2048 -nodes -keyout "$dir/key.pem" -out "$dir/cert.pem" -days 2 \
  -subj /CN=localhost -addext "subjectAltName=IP:127.0.0.1,DNS:localhost" 2>/dev/null
openssl req -x509 -newkey rsa:2048 -nodes -keyout "$dir/other_key.pem" -out "$dir/other.pem" -days 2 \
  -subj /CN=localhost -addext "subjectAltName=IP:127.0.0.1" 2>/dev/null
"$ibrac" serve "$dir/head.nrrd" --tf ct-skin --size 64x64 --listen 127.0.0.1:0 --token-file "$dir/token" \
  --timeout 5 --tls-cert "$dir/cert.pem" --tls-key "$dir/key.pem" >"$dir/tls.log" 2>&1 &
tlsserver=$!
trap 'kill $server $tlsserver 2>/dev/null' EXIT
tport=$(wait_port "$dir/tls.log") || exit 1
grep -q "(TLS)" "$dir/tls.log" || { echo "FAIL the server does not say TLS"; fail=1; }
if "$ibrac" connect "127.0.0.1:$tport" --token-file "$dir/token" --path "$dir/p.json" --out "$dir/tls" \
    --tls --tls-ca "$dir/cert.pem" --quiet >"$dir/tlsc.log" 2>&1 && grep -q "over TLS" "$dir/tlsc.log"; then
  echo "ok   $(cat "$dir/tlsc.log")"
  for f in "$dir"/arc/*.png; do
    cmp -s "$f" "$dir/tls/$(basename "$f")" || { echo "FAIL TLS $(basename "$f") differs"; fail=1; }
  done
else
  echo "FAIL TLS client:"; cat "$dir/tlsc.log"; fail=1
fi
if "$ibrac" connect "127.0.0.1:$tport" --token-file "$dir/token" --out "$dir/tls_bad" --tls --tls-ca "$dir/other.pem" \
    --quiet >/dev/null 2>"$dir/err"; then
  echo "FAIL a client trusting another certificate connected"; fail=1
else
  grep -q "certificate verify failed" "$dir/err" && echo "ok   untrusted certificate: $(cat "$dir/err")" ||
    { echo "FAIL untrusted certificate: $(cat "$dir/err")"; fail=1; }
fi
if "$ibrac" connect "127.0.0.1:$tport" --token-file "$dir/token" --out "$dir/tls_plain" --timeout 5 --quiet \
    >/dev/null 2>"$dir/err"; then
  echo "FAIL a plain client was served by the TLS server"; fail=1
else
  echo "ok   plain client to the TLS server: $(cat "$dir/err")"
fi
kill -0 $tlsserver 2>/dev/null && echo "ok   the TLS server survived" || { echo "FAIL the TLS server died"; fail=1; }
# The video coding streamed (protocol 2): the frames equal its archive's bit for bit, a preview
# for every frame after the first, and a protocol-1 client is refused in one line.
"$ibrac" serve "$dir/head.nrrd" --tf ct-skin --size 64x64 --listen 127.0.0.1:0 --coding video \
  --speed 8 --anchor-every 4 --token-file "$dir/token" --timeout 5 >"$dir/vserve.log" 2>&1 &
vserver=$!
trap 'kill $server $tlsserver $vserver 2>/dev/null' EXIT
vport=$(wait_port "$dir/vserve.log") || exit 1
if "$ibrac" connect "127.0.0.1:$vport" --token-file "$dir/token" --path "$dir/p.json" --out "$dir/vnet" \
    --preview >"$dir/vconnect.log" 2>&1; then
  echo "ok   video: $(tail -1 "$dir/vconnect.log")"
else
  echo "FAIL video client:"; cat "$dir/vconnect.log"; fail=1
fi
np=$(ls "$dir"/vnet/*_preview.png 2>/dev/null | wc -l)
[ "$np" -eq 11 ] && echo "ok   video: 11 immediate previews" || { echo "FAIL video: $np previews"; fail=1; }
rm -f "$dir"/vnet/*_preview.png
"$ibrac" encode "$dir/head.nrrd" --tf ct-skin --path "$dir/p.json" --coding video --speed 8 \
  --anchor-every 4 --warp-min-degrees 0 -o "$dir/v.ibrac" --quiet >/dev/null
"$ibrac" decode "$dir/v.ibrac" --out "$dir/varc" --quiet >/dev/null
n=0
for f in "$dir"/varc/*.png; do
  cmp -s "$f" "$dir/vnet/$(basename "$f")" || { echo "FAIL video $(basename "$f") differs from the archive's"; fail=1; }
  n=$((n + 1))
done
[ "$n" -eq 12 ] && echo "ok   video: 12 streamed frames equal the archive's" || { echo "FAIL video: $n frames"; fail=1; }
# The paper coding's stream has no error-bounded layer: a server refuses --max-error with it in one
# line, exit 1 (it would otherwise stream lossy I-frames with no bound).
"$ibrac" serve "$dir/head.nrrd" --max-error 4 --token-file "$dir/token" 2>"$dir/err"
rc=$?
[ "$rc" -eq 1 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && echo "ok   $(cat "$dir/err")" ||
  { echo "FAIL serve --max-error (paper): rc=$rc $(cat "$dir/err")"; fail=1; }
# A video server with these extra options streams the path's 12 frames bit for bit as `encode`
# writes them with the same options into $dir/NAME.ibrac. The server keeps running (its port in
# $stream_port, its pid in $stream_pid) for the caller's further checks.
# Usage: streamed_equals_archive NAME OPTION...
stream_pids=""
streamed_equals_archive() {
  local name=$1
  shift
  "$ibrac" serve "$dir/head.nrrd" --tf ct-skin --size 64x64 --listen 127.0.0.1:0 --coding video \
    --speed 8 --anchor-every 4 "$@" --token-file "$dir/token" --timeout 5 >"$dir/$name.log" 2>&1 &
  stream_pid=$!
  stream_pids="$stream_pids $stream_pid"
  trap 'kill $server $tlsserver $vserver $stream_pids 2>/dev/null' EXIT
  stream_port=$(wait_port "$dir/$name.log") || exit 1
  "$ibrac" connect "127.0.0.1:$stream_port" --token-file "$dir/token" --path "$dir/p.json" \
    --out "$dir/$name.net" --quiet >"$dir/$name.connect.log" 2>&1 ||
    { echo "FAIL $name client:"; cat "$dir/$name.connect.log"; fail=1; }
  "$ibrac" encode "$dir/head.nrrd" --tf ct-skin --path "$dir/p.json" --coding video --speed 8 \
    --anchor-every 4 --warp-min-degrees 0 "$@" -o "$dir/$name.ibrac" --quiet >/dev/null
  "$ibrac" decode "$dir/$name.ibrac" --out "$dir/$name.arc" --quiet >/dev/null
  local n=0 f
  for f in "$dir/$name.arc"/*.png; do
    cmp -s "$f" "$dir/$name.net/$(basename "$f")" && n=$((n + 1))
  done
  [ "$n" -eq 12 ] && echo "ok   $name: 12 streamed frames equal the archive's" ||
    { echo "FAIL $name: $n of 12 frames equal"; fail=1; }
}
# The error-bounded video coding (VCOR, protocol 4): every frame within the bound (verify of the
# archive), and a protocol-3 client refused.
streamed_equals_archive bounded --max-error 6
/usr/bin/python3 "$here/bad_clients.py" "$stream_port" "$dir/token" version-3-at-a-bounded-server || fail=1
kill $stream_pid 2>/dev/null
"$ibrac" verify "$dir/bounded.ibrac" "$dir/head.nrrd" | tail -1 | grep -q "max error [0-6]$" &&
  echo "ok   bounded: within 6" ||
  { echo "FAIL bounded: $("$ibrac" verify "$dir/bounded.ibrac" "$dir/head.nrrd" | tail -1)"; fail=1; }
# Exact (E 0): the layer's intra images (CORR coding 3) streamed, every frame the render's.
streamed_equals_archive exact --max-error 0
kill $stream_pid 2>/dev/null
"$ibrac" verify "$dir/exact.ibrac" "$dir/head.nrrd" | tail -1 | grep -q "max error 0$" &&
  echo "ok   exact: every frame equal to the render" ||
  { echo "FAIL exact: $("$ibrac" verify "$dir/exact.ibrac" "$dir/head.nrrd" | tail -1)"; fail=1; }
# A server coding the paper's final image (--source final-image): not the render source's frames.
streamed_equals_archive final-image --source final-image
kill $stream_pid 2>/dev/null
cmp -s "$dir/v.ibrac" "$dir/final-image.ibrac" &&
  { echo "FAIL --source final-image served the render's frames"; fail=1; }
/usr/bin/python3 "$here/bad_clients.py" "$vport" "$dir/token" version-1-at-a-video-server || fail=1
kill -0 $vserver 2>/dev/null && echo "ok   the video server survived" || { echo "FAIL the video server died"; fail=1; }
# Surfaces (issue 17): a server rendering an isosurface with the volume streams I-frames with
# their object id planes (HEAD rules bit 2); the client decodes them to the archive's frames.
"$ibrac" serve "$dir/head.nrrd" --tf ct-bone --isosurface 500 --size 64x64 --listen 127.0.0.1:0 \
  --token-file "$dir/token" --timeout 5 >"$dir/sserve.log" 2>&1 &
sserver=$!
trap 'kill $server $tlsserver $vserver $sserver 2>/dev/null' EXIT
sport=$(wait_port "$dir/sserve.log") || exit 1
if "$ibrac" connect "127.0.0.1:$sport" --token-file "$dir/token" --path "$dir/p.json" --out "$dir/surf" \
    --quiet >"$dir/sconnect.log" 2>&1; then
  echo "ok   surfaces: $(tail -1 "$dir/sconnect.log")"
else
  echo "FAIL surfaces client:"; cat "$dir/sconnect.log"; fail=1
fi
"$ibrac" encode "$dir/head.nrrd" --tf ct-bone --isosurface 500 --path "$dir/p.json" --references newest \
  -o "$dir/s.ibrac" --quiet >/dev/null
"$ibrac" info "$dir/s.ibrac" | grep -q "object ids" || { echo "FAIL the surfaces archive has no object ids"; fail=1; }
"$ibrac" decode "$dir/s.ibrac" --out "$dir/sarc" --quiet >/dev/null
n=0
for f in "$dir"/sarc/*.png; do
  cmp -s "$f" "$dir/surf/$(basename "$f")" || { echo "FAIL surfaces $(basename "$f") differs from the archive's"; fail=1; }
  n=$((n + 1))
done
[ "$n" -eq 12 ] && echo "ok   surfaces: 12 streamed frames equal the archive's" || { echo "FAIL surfaces: $n frames"; fail=1; }
exec 3>&-
exit $fail
