#!/usr/bin/env python3
"""Mutations behind the checksums: random bytes of a v2 archive's VFRM chunks (AV1 units, depth,
camera, flags) are changed and the chunk's CRC mended, so the AV1 and depth decoders see them.
Every file must give a clean error (exit 1, one line) or decode with every checksum matching:
never a crash, a hang or a silently wrong picture.

Also used on a version-1 archive's chunks (the fifth argument: chunk types, comma-separated;
default VFRM).

Usage: video_mutations.py IBRAC_DECODE ARCHIVE N SCRATCH_DIR [CHUNK_TYPES]"""
import os
import random
import struct
import subprocess
import sys
import zlib

decode, archive, n, scratch = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
types = [t.encode() for t in (sys.argv[5] if len(sys.argv) > 5 else "VFRM").split(",")]
os.makedirs(scratch, exist_ok=True)
data = open(archive, "rb").read()
chunks, pos = [], 12
while pos + 12 <= len(data):
    length = struct.unpack("<I", data[pos + 4:pos + 8])[0]
    chunks.append((data[pos:pos + 4], pos, length))
    pos += 12 + length
frames = [c for c in chunks if c[0] in types]
assert frames, f"no {types} chunk in " + archive
rng = random.Random(12)
codes = {}
bad = 0
for i in range(n):
    b = bytearray(data)
    _, at, length = rng.choice(frames)
    for _ in range(rng.randint(1, 6)):
        b[at + 8 + rng.randrange(length)] = rng.randrange(256)
    b[at + 8 + length:at + 12 + length] = struct.pack("<I", zlib.crc32(bytes(b[at:at + 8 + length])))
    path = os.path.join(scratch, "mutant.ibrac")
    open(path, "wb").write(b)
    r = subprocess.run([decode, path, "--out", os.path.join(scratch, "out"), "--quiet"],
                       capture_output=True, text=True, timeout=60)
    codes[r.returncode] = codes.get(r.returncode, 0) + 1
    lines = r.stderr.strip().splitlines()
    if r.returncode not in (0, 1) or (r.returncode == 1 and len(lines) != 1):
        bad += 1
        keep = os.path.join(scratch, f"bad_{i}.ibrac")
        open(keep, "wb").write(b)
        print(f"FAIL mutant {i}: exit {r.returncode}, stderr {r.stderr[-200:]!r} (kept {keep})")
print(f"{n} mutants behind the CRC: exit codes {codes}; {bad} bad")
sys.exit(1 if bad else 0)
