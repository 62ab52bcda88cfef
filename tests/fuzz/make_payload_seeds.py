#!/usr/bin/env python3
"""Seeds for payload_fuzz from the archive corpus: every IFRM, PFRM and VFRM payload, and the
colour plane, depth plane (and front plane) and residual inside them, and every CORR payload, each behind payload_fuzz's selector byte and
the archive's width and height. Usage: make_payload_seeds.py ARCHIVE_CORPUS OUT_DIR"""
import os
import struct
import sys

src, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
n = 0


def seed(selector, w, h, payload):
    global n
    with open(os.path.join(out, "seed_%03d_%d" % (n, selector)), "wb") as f:
        f.write(bytes([selector]) + struct.pack("<HH", w, h) + payload)
    n += 1


for name in sorted(os.listdir(src)):
    data = open(os.path.join(src, name), "rb").read()
    pos, w, h = 12, 0, 0
    while pos + 6 <= len(data):
        if data[pos] == 0x01:  # a short VFRM chunk (VIDC frame layout 2): tag, LEB128 length
            length, shift, at = 0, 0, pos + 1
            while data[at] & 0x80:
                length |= (data[at] & 0x7F) << shift
                shift, at = shift + 7, at + 1
            length |= data[at] << shift
            tag, body = b"VFRM", data[at + 1:at + 1 + length]
            pos = at + 1 + length + 4
        else:
            tag, length = data[pos:pos + 4], struct.unpack("<I", data[pos + 4:pos + 8])[0]
            body = data[pos + 8:pos + 8 + length]
            pos += 12 + length
        if tag == b"HEAD":
            w, h = struct.unpack("<II", body[:8])
        elif tag == b"IFRM":
            seed(0, w, h, body)
            at = 4 + 4 + 176 + 4
            clen = struct.unpack("<I", body[at + 2:at + 6])[0]
            seed(3, w, h, body[at + 6:at + 6 + clen])
            at += 6 + clen
            dlen = struct.unpack("<I", body[at + 1:at + 5])[0]
            seed(4, w, h, body[at + 5:at + 5 + dlen])
            at += 5 + dlen
            if at < len(body):  # the optional front plane, coded as a depth plane
                flen = struct.unpack("<I", body[at + 1:at + 5])[0]
                seed(4, w, h, body[at + 5:at + 5 + flen])
        elif tag == b"PFRM":
            seed(1, w, h, body)
            at = 4 + 4 + 176 + 4 + 1 + 4
            rlen = struct.unpack("<I", body[at:at + 4])[0]
            seed(5, w, h, body[at + 4:at + 4 + rlen])
        elif tag == b"VFRM":
            seed(2, w, h, body)
        elif tag == b"CORR":
            seed(6, w, h, body)
print("wrote %d seeds to %s" % (n, out))
