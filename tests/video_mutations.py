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


def chunk_list(data):
    """(type, offset, header bytes, payload length) of every chunk; a VFRM may be a short chunk
    (VIDC frame layout 2, docs/format.md: tag 0x01, a LEB128 length, payload, CRC)."""
    chunks, pos = [], 12
    while pos + 6 <= len(data):
        if data[pos] == 0x01:
            length, shift, at = 0, 0, pos + 1
            while data[at] & 0x80:
                length |= (data[at] & 0x7F) << shift
                shift, at = shift + 7, at + 1
            length |= data[at] << shift
            chunks.append((b"VFRM", pos, at + 1 - pos, length))
            pos = at + 1 + length + 4
            continue
        length = struct.unpack("<I", data[pos + 4:pos + 8])[0]
        chunks.append((data[pos:pos + 4], pos, 8, length))
        pos += 12 + length
    return chunks


frames = [c for c in chunk_list(data) if c[0] in types]
assert frames, f"no {types} chunk in " + archive
rng = random.Random(12)
codes = {}
bad = 0
for i in range(n):
    b = bytearray(data)
    _, at, header, length = rng.choice(frames)
    for _ in range(rng.randint(1, 6)):
        b[at + header + rng.randrange(length)] = rng.randrange(256)
    end = at + header + length
    b[end:end + 4] = struct.pack("<I", zlib.crc32(bytes(b[at:end])))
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
