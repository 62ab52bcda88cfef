#!/usr/bin/env bash
# A real PACS behind a real server (issue 16): Orthanc with its DICOMweb plugin on loopback, with
# basic authentication, behind a TLS terminator (socat, as nginx in front of Orthanc in its
# deployment guide; Debian's Orthanc 1.10 crashed on its own first HTTPS request) with a
# certificate made here, holding series this test writes; `ibrac serve --pacs` lists and
# retrieves them; `ibrac connect --list` shows them and `--series UID` opens one, whose frames
# equal those of a server reading the same series from a folder, bit for bit. Also: wrong PACS
# credentials, a PACS certificate the server does not trust, an unknown series, a series the loader refuses (a missing slice), the cache's
# size limit. Usage: pacs_test.sh IBRAC DIR
set -u
ibrac=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"
fail=0
pids=()
trap 'kill ${pids[*]} 2>/dev/null' EXIT
here=$(dirname "$0")
free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
# The port a server prints in LOG ("listening on 127.0.0.1:PORT"), within 30 s.
wait_port() {
  for _ in $(seq 300); do
    p=$(sed -n 's/^listening on 127.0.0.1:\([0-9]*\).*$/\1/p' "$1")
    [ -n "$p" ] && { echo "$p"; return 0; }
    sleep 0.1
  done
  return 1
}

http=$(free_port)
openssl req -x509 -newkey rsa:2048 -nodes -keyout "$dir/key.pem" -out "$dir/cert.pem" -days 2 \
  -subj /CN=localhost -addext "subjectAltName=IP:127.0.0.1,DNS:localhost" 2>/dev/null
openssl req -x509 -newkey rsa:2048 -nodes -keyout "$dir/other_key.pem" -out "$dir/other.pem" -days 2 \
  -subj /CN=localhost -addext "subjectAltName=IP:127.0.0.1" 2>/dev/null
cat "$dir/cert.pem" "$dir/key.pem" >"$dir/orthanc.pem"
cat >"$dir/orthanc.json" <<JSON
{ "Name": "ibrac-test", "StorageDirectory": "$dir/orthanc-db", "IndexDirectory": "$dir/orthanc-db",
  "HttpPort": $http, "DicomServerEnabled": false, "RemoteAccessAllowed": false,
  "AuthenticationEnabled": true, "RegisteredUsers": {"radiologist": "s3cret-pass"},
  "Plugins": ["/usr/share/orthanc/plugins/libOrthancDicomWeb.so"],
  "DicomWeb": {"Enable": true, "Root": "/dicom-web/"} }
JSON
/usr/sbin/Orthanc "$dir/orthanc.json" >"$dir/orthanc.log" 2>&1 &
pids+=($!)
https=$(free_port)
socat "OPENSSL-LISTEN:$https,bind=127.0.0.1,reuseaddr,fork,cert=$dir/orthanc.pem,verify=0" \
  "TCP:127.0.0.1:$http" 2>"$dir/socat.log" &
pids+=($!)
pacs="https://127.0.0.1:$https/dicom-web"
rest() { curl -sf --cacert "$dir/cert.pem" -u radiologist:s3cret-pass "$@"; }
for _ in $(seq 100); do
  rest "https://127.0.0.1:$https/system" >/dev/null && break
  sleep 0.1
done
rest "https://127.0.0.1:$https/system" >/dev/null ||
  { echo "FAIL Orthanc did not start: $(tail -3 "$dir/orthanc.log")"; exit 1; }
echo "ok   Orthanc on port $http, HTTPS on $https"

# The series: a 96^3 head phantom (1.8 MB), and the generated CT series (one with a slice missing).
"$ibrac" phantom head --size 96 --out "$dir/head_dicom" --dicom-series 1.2.826.0.1.3680043.9.7777.96 >/dev/null
/usr/bin/python3 "$here/make_dicom.py" "$dir/gen" >/dev/null
for f in "$dir"/head_dicom/*.dcm "$dir"/gen/series_regular/*.dcm "$dir"/gen/series_missing/*.dcm; do
  rest -X POST --data-binary "@$f" "https://127.0.0.1:$https/instances" >/dev/null ||
    { echo "FAIL upload $f"; fail=1; }
done

printf 's3cret-pass\n' >"$dir/password"
printf 'wrong\n' >"$dir/wrong_password"
printf 'a-token-of-sixteen-chars-or-more\n' >"$dir/token" && chmod 600 "$dir/token"
scene=(--tf ct-skin --size 64x64)
# Refused at start, in one line: wrong credentials; a certificate the server does not trust
# (the system's store, another one).
refused_at_start() {  # NAME PATTERN SERVE_ARGS...
  local name=$1 pattern=$2
  shift 2
  if timeout 60 "$ibrac" serve --pacs "$pacs" "$@" "${scene[@]}" --token-file "$dir/token" \
      >/dev/null 2>"$dir/err"; then
    echo "FAIL a server started with $name"; fail=1
  else
    [ "$(wc -l <"$dir/err")" -eq 1 ] && grep -q "$pattern" "$dir/err" &&
      echo "ok   $name: $(cat "$dir/err")" || { echo "FAIL $name: $(cat "$dir/err")"; fail=1; }
  fi
}
refused_at_start "wrong PACS password" "refused the credentials" --pacs-user radiologist \
  --pacs-password-file "$dir/wrong_password" --pacs-ca "$dir/cert.pem"
refused_at_start "an untrusted PACS certificate" "certificate" --pacs-user radiologist \
  --pacs-password-file "$dir/password"
refused_at_start "another PACS certificate" "certificate" --pacs-user radiologist \
  --pacs-password-file "$dir/password" --pacs-ca "$dir/other.pem"

"$ibrac" serve --pacs "$pacs" --pacs-user radiologist --pacs-password-file "$dir/password" \
  --pacs-ca "$dir/cert.pem" --pacs-cache "$dir/cache" --pacs-cache-mb 1 "${scene[@]}" --listen 127.0.0.1:0 \
  --token-file "$dir/token" >"$dir/serve.log" 2>&1 &
pids+=($!)
port=$(wait_port "$dir/serve.log") || { echo "FAIL serve --pacs: $(cat "$dir/serve.log")"; exit 1; }
"$ibrac" serve "$dir/head_dicom" "${scene[@]}" --listen 127.0.0.1:0 --token-file "$dir/token" \
  >"$dir/serve_folder.log" 2>&1 &
pids+=($!)
fport=$(wait_port "$dir/serve_folder.log") || { echo "FAIL serve FOLDER"; exit 1; }

"$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --list >"$dir/list.txt" 2>"$dir/err" &&
  grep -q "IBRAC^PHANTOM" "$dir/list.txt" && grep -q -- "--series 1.2.826.0.1.3680043.9.7777.96" "$dir/list.txt" &&
  grep -q "Test^Series" "$dir/list.txt" && echo "ok   connect --list" ||
  { echo "FAIL connect --list: $(cat "$dir/list.txt" "$dir/err")"; fail=1; }
"$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --list --json >"$dir/list.json" &&
  /usr/bin/python3 - "$dir/list.json" <<'PY' && echo "ok   connect --list --json" || { echo "FAIL --list --json"; fail=1; }
import json, sys
studies = json.load(open(sys.argv[1]))["studies"]
head = [s for s in studies if s["patientName"] == "IBRAC^PHANTOM"][0]
series = head["series"][0]
assert series["uid"] == "1.2.826.0.1.3680043.9.7777.96" and series["instances"] == 96, series
assert series["modality"] == "CT" and head["studyDate"], head
PY
"$ibrac" connect "127.0.0.1:$port" --token-file "$dir/wrong_password" --list >/dev/null 2>"$dir/err" &&
  { echo "FAIL a list without the token"; fail=1; } ||
  { grep -q "authentication failed" "$dir/err" && echo "ok   no list without the token" ||
    { echo "FAIL list without token: $(cat "$dir/err")"; fail=1; }; }

# Opened by its UID, the PACS's series gives the frames a server reading the folder gives.
"$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --series 1.2.826.0.1.3680043.9.7777.96 \
  --frames 6 --out "$dir/from_pacs" --quiet --timeout 120 >"$dir/c1.log" 2>&1 || { echo "FAIL --series: $(cat "$dir/c1.log")"; fail=1; }
"$ibrac" connect "127.0.0.1:$fport" --token-file "$dir/token" --frames 6 --out "$dir/from_folder" --quiet \
  >/dev/null 2>&1 || { echo "FAIL connect to the folder server"; fail=1; }
same=1
for k in 0 1 2 3 4 5; do
  cmp -s "$dir/from_pacs/frame_000$k.png" "$dir/from_folder/frame_000$k.png" || same=0
done
[ $same -eq 1 ] && echo "ok   the PACS series' 6 frames equal the folder's bit for bit" ||
  { echo "FAIL the PACS series' frames differ from the folder's"; fail=1; }
[ -d "$dir/cache/1.2.826.0.1.3680043.9.7777.96" ] && echo "ok   the series is in the cache" ||
  { echo "FAIL nothing cached: $(ls "$dir/cache")"; fail=1; }

# A second series pushes the first out of the 1 MiB cache (the head is 96 slices of 18 KiB).
regular=$(/usr/bin/python3 -c "import json; print([r['uid'] for s in json.load(open('$dir/list.json'))['studies'] for r in s['series'] if r['instances'] == 6][0])")
"$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --series "$regular" --frames 2 \
  --out "$dir/regular" --quiet --timeout 120 >/dev/null 2>"$dir/err" || { echo "FAIL open $regular: $(cat "$dir/err")"; fail=1; }
[ -d "$dir/cache/$regular" ] && [ ! -d "$dir/cache/1.2.826.0.1.3680043.9.7777.96" ] &&
  echo "ok   the cache keeps within its limit (least recently used series deleted)" ||
  { echo "FAIL cache limit: $(ls "$dir/cache")"; fail=1; }

# Refusals reach the client in one line; the server goes on.
missing=$(/usr/bin/python3 -c "import json; print([r['uid'] for s in json.load(open('$dir/list.json'))['studies'] for r in s['series'] if r['instances'] == 5][0])")
for uid in "$missing" 1.2.3.999; do
  if "$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --series "$uid" --frames 1 \
      --out "$dir/bad" --timeout 120 >/dev/null 2>"$dir/err"; then
    echo "FAIL series $uid was served"; fail=1
  else
    [ "$(wc -l <"$dir/err")" -eq 1 ] && echo "ok   series $uid refused: $(cat "$dir/err")" ||
      { echo "FAIL series $uid: $(cat "$dir/err")"; fail=1; }
  fi
done
grep -q "missing slice" "$dir/err" && { echo "FAIL the unknown series' error"; fail=1; }
"$ibrac" connect "127.0.0.1:$port" --token-file "$dir/token" --list >/dev/null 2>&1 &&
  echo "ok   the server still answers" || { echo "FAIL the server stopped"; fail=1; }
exit $fail
