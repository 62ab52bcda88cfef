#!/usr/bin/env python3
"""Writes DICOM RT Dose files byte by byte (explicit VR little endian), the kinds other
projects' public test files have: one frame without Number of Frames (GDCM 3.0 asserts on it
while ITK probes the file) and a real dose grid of several frames (geometry from the Grid Frame
Offset Vector). Usage: make_rtdose.py OUT_DIR"""
import os
import struct
import sys


def element(group, elem, vr, value):
    if isinstance(value, str):
        value = value.encode()
        if len(value) % 2:
            value += b"\0" if vr == "UI" else b" "
    if vr in ("OB", "OW", "SQ", "UN", "UT"):
        return struct.pack("<HH2sHI", group, elem, vr.encode(), 0, len(value)) + value
    return struct.pack("<HH2sH", group, elem, vr.encode(), len(value)) + value


def rtdose(frames, rows=8, cols=6, with_number_of_frames=True):
    sop_class, sop = "1.2.840.10008.5.1.4.1.1.481.2", "1.2.826.0.1.3680043.9.7777.%d" % frames
    meta = (element(0x0002, 0x0001, "OB", b"\0\1") + element(0x0002, 0x0002, "UI", sop_class) +
            element(0x0002, 0x0003, "UI", sop) + element(0x0002, 0x0010, "UI", "1.2.840.10008.1.2.1"))
    meta = element(0x0002, 0x0000, "UL", struct.pack("<I", len(meta))) + meta
    pixels = b"".join(struct.pack("<H", (100 * f + 7 * r + c) % 65536)
                      for f in range(frames) for r in range(rows) for c in range(cols))
    ds = [element(0x0008, 0x0016, "UI", sop_class), element(0x0008, 0x0018, "UI", sop),
          element(0x0008, 0x0060, "CS", "RTDOSE"), element(0x0010, 0x0010, "PN", "Test^Dose"),
          element(0x0020, 0x000D, "UI", sop + ".1"), element(0x0020, 0x000E, "UI", sop + ".2"),
          element(0x0020, 0x0032, "DS", "-10\\-20\\30"),
          element(0x0020, 0x0037, "DS", "1\\0\\0\\0\\1\\0"),
          element(0x0028, 0x0002, "US", struct.pack("<H", 1)),
          element(0x0028, 0x0004, "CS", "MONOCHROME2")]
    if with_number_of_frames:
        ds.append(element(0x0028, 0x0008, "IS", str(frames)))
    ds += [element(0x0028, 0x0009, "AT", struct.pack("<HH", 0x3004, 0x000C)),
           element(0x0028, 0x0010, "US", struct.pack("<H", rows)),
           element(0x0028, 0x0011, "US", struct.pack("<H", cols)),
           element(0x0028, 0x0030, "DS", "2.5\\2"),
           element(0x0028, 0x0100, "US", struct.pack("<H", 16)),
           element(0x0028, 0x0101, "US", struct.pack("<H", 16)),
           element(0x0028, 0x0102, "US", struct.pack("<H", 15)),
           element(0x0028, 0x0103, "US", struct.pack("<H", 0)),
           element(0x3004, 0x0002, "CS", "GY"), element(0x3004, 0x000A, "CS", "PHYSICAL"),
           element(0x3004, 0x000C, "DS", "\\".join(str(3 * f) for f in range(max(frames, 2)))),
           element(0x3004, 0x000E, "DS", "0.001"),
           element(0x7FE0, 0x0010, "OW", pixels)]
    return b"\0" * 128 + b"DICM" + meta + b"".join(ds)


out = sys.argv[1]
os.makedirs(out, exist_ok=True)
open(os.path.join(out, "rtdose_one_frame.dcm"), "wb").write(rtdose(1, with_number_of_frames=False))
open(os.path.join(out, "rtdose_grid.dcm"), "wb").write(rtdose(5))
