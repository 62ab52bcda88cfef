#!/usr/bin/env python3
"""Writes DICOM files byte by byte (explicit VR little endian), the kinds other projects' public
test files have (issue 14):
- RT Dose: one frame without Number of Frames (GDCM 3.0 asserts on it while ITK probes the
  file) and a real dose grid of several frames (geometry from the Grid Frame Offset Vector);
- CT series, one slice per file: a regular one, one with a slice missing, one with uneven
  spacing, two slices at one position, mixed orientations, and a gantry tilt (slice planes
  tilted against the table's motion: a sheared grid);
- an enhanced (multi-frame) MR image: every slice in one file, geometry in functional groups.
Usage: make_dicom.py OUT_DIR"""
import math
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




def item(payload):
    return struct.pack("<HHI", 0xFFFE, 0xE000, len(payload)) + payload


def sequence(group, elem, items):
    return element(group, elem, "SQ", b"".join(item(i) for i in items))


def ds_list(values):
    return "\\".join("%.6g" % v for v in values)


def meta_header(sop_class, sop):
    meta = (element(0x0002, 0x0001, "OB", b"\0\1") + element(0x0002, 0x0002, "UI", sop_class) +
            element(0x0002, 0x0003, "UI", sop) + element(0x0002, 0x0010, "UI", "1.2.840.10008.1.2.1"))
    return b"\0" * 128 + b"DICM" + element(0x0002, 0x0000, "UL", struct.pack("<I", len(meta))) + meta


def pixel_module(rows, cols, frames=None):
    out = [element(0x0028, 0x0002, "US", struct.pack("<H", 1)),
           element(0x0028, 0x0004, "CS", "MONOCHROME2")]
    if frames is not None:
        out.append(element(0x0028, 0x0008, "IS", str(frames)))
    out += [element(0x0028, 0x0010, "US", struct.pack("<H", rows)),
            element(0x0028, 0x0011, "US", struct.pack("<H", cols))]
    return out


def bits_module():
    return [element(0x0028, 0x0100, "US", struct.pack("<H", 16)),
            element(0x0028, 0x0101, "US", struct.pack("<H", 16)),
            element(0x0028, 0x0102, "US", struct.pack("<H", 15)),
            element(0x0028, 0x0103, "US", struct.pack("<H", 1))]


def pixels(frames, rows, cols):
    return element(0x7FE0, 0x0010, "OW", b"".join(
        struct.pack("<h", 100 * f + 7 * r + c) for f in range(frames)
        for r in range(rows) for c in range(cols)))


CT = "1.2.840.10008.5.1.4.1.1.2"
ENHANCED_MR = "1.2.840.10008.5.1.4.1.1.4.1"
UID = "1.2.826.0.1.3680043.9.7777."


def ct_slice(series, number, position, orientation, rows=8, cols=6):
    sop = UID + "%d.%d" % (series, number)
    ds = [element(0x0008, 0x0016, "UI", CT), element(0x0008, 0x0018, "UI", sop),
          element(0x0008, 0x0060, "CS", "CT"), element(0x0010, 0x0010, "PN", "Test^Series"),
          element(0x0018, 0x0050, "DS", "2.5"),
          element(0x0020, 0x000D, "UI", UID + "1"), element(0x0020, 0x000E, "UI", UID + "%d" % series),
          element(0x0020, 0x0013, "IS", str(number + 1)),
          element(0x0020, 0x0032, "DS", ds_list(position)),
          element(0x0020, 0x0037, "DS", ds_list(orientation))]
    ds += pixel_module(rows, cols) + [element(0x0028, 0x0030, "DS", "1.5\\1.25")] + bits_module()
    ds.append(pixels(1, rows, cols))
    return meta_header(CT, sop) + b"".join(ds)


def write_series(folder, series, positions, orientations):
    os.makedirs(folder, exist_ok=True)
    for i, (p, o) in enumerate(zip(positions, orientations)):
        open(os.path.join(folder, "slice%02d.dcm" % i), "wb").write(ct_slice(series, i, p, o))


def enhanced_mr(frames=4, rows=8, cols=6, gap=3.0):
    sop = UID + "900"
    shared = (sequence(0x0020, 0x9116, [element(0x0020, 0x0037, "DS", ds_list(AXIAL))]) +
              sequence(0x0028, 0x9110, [element(0x0018, 0x0050, "DS", "2") +
                                        element(0x0018, 0x0088, "DS", str(gap)) +
                                        element(0x0028, 0x0030, "DS", "1.5\\1.25")]))
    per_frame = [sequence(0x0020, 0x9113, [element(0x0020, 0x0032, "DS",
                                                   ds_list((-10, -20, 30 + gap * f)))])
                 for f in range(frames)]
    ds = [element(0x0008, 0x0016, "UI", ENHANCED_MR), element(0x0008, 0x0018, "UI", sop),
          element(0x0008, 0x0060, "CS", "MR"), element(0x0010, 0x0010, "PN", "Test^Enhanced"),
          element(0x0020, 0x000D, "UI", UID + "1"), element(0x0020, 0x000E, "UI", UID + "901")]
    ds += pixel_module(rows, cols, frames) + bits_module()
    ds += [sequence(0x5200, 0x9229, [shared]), sequence(0x5200, 0x9230, per_frame),
           pixels(frames, rows, cols)]
    return meta_header(ENHANCED_MR, sop) + b"".join(ds)


AXIAL = (1, 0, 0, 0, 1, 0)
TILT = math.radians(15)
# Slice planes tilted 15 degrees about x (the columns lean towards z); the table moves along z.
TILTED = (1, 0, 0, 0, math.cos(TILT), -math.sin(TILT))


def main(out):
    os.makedirs(out, exist_ok=True)
    open(os.path.join(out, "rtdose_one_frame.dcm"), "wb").write(rtdose(1, with_number_of_frames=False))
    open(os.path.join(out, "rtdose_grid.dcm"), "wb").write(rtdose(5))
    z = [2.5 * i for i in range(6)]
    regular = [(-10, -20, 30 + zi) for zi in z]
    write_series(os.path.join(out, "series_regular"), 10, regular, [AXIAL] * 6)
    write_series(os.path.join(out, "series_missing"), 11, regular[:3] + regular[4:], [AXIAL] * 5)
    uneven = [(-10, -20, 30 + zi) for zi in (0, 2.5, 5, 8, 10.5, 13)]
    write_series(os.path.join(out, "series_uneven"), 12, uneven, [AXIAL] * 6)
    write_series(os.path.join(out, "series_duplicate"), 13, regular[:3] + regular[2:5], [AXIAL] * 6)
    write_series(os.path.join(out, "series_orientations"), 14, regular,
                 [AXIAL] * 3 + [TILTED] * 3)
    write_series(os.path.join(out, "series_tilt"), 15, regular, [TILTED] * 6)
    open(os.path.join(out, "enhanced_mr.dcm"), "wb").write(enhanced_mr())


if __name__ == "__main__":
    main(sys.argv[1])
