#!/usr/bin/env python3
"""Hostile sweep of the chainmail tool (issue 12): hundreds of generated bad inputs, one
class at a time, each of which must be refused the documented way:

  * stderr is exactly one line, starting "chainmail: " (no control characters);
  * exit status 1 or 2, never 0 and never a signal;
  * no output file appears, an existing output or input keeps its bytes;
  * no staging folder (.cm*) or temporary file is left behind.

Usage: hostile_sweep.py CHAINMAIL_EXE [--every N] [CLASS...]
(prints one line per failure, exit 1 if any; --every N runs every N-th case only)
Classes: vts nrrd nifti metaimage moves outputs dicom vti.  Deterministic: the same cases every
run. Warning lines ("chainmail: warning: ...") may come before the one error line.
"""
import gzip
import hashlib
import os
import random
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib
from concurrent.futures import ThreadPoolExecutor

EXE = sys.argv[1] if len(sys.argv) > 1 else "chainmail"
MOVE = b"1 1 1 1.2 1 1\n"


# ---------------------------------------------------------------------------- valid seeds
def vts(encoding, compressed, n=4):
    """A VTK XML structured grid of n^3 points with one point-data array, written as VTK
    writes it: inline base64 ("binary"), appended base64 or appended raw."""
    pts = b"".join(struct.pack("<3f", i, j, k) for k in range(n) for j in range(n) for i in range(n))
    lab = bytes([1] * n ** 3)
    import base64

    def block(data):
        if compressed:
            z = zlib.compress(data)
            return struct.pack("<4I", 1, len(data), len(data), len(z)), z
        return struct.pack("<I", len(data)), data

    comp = ' compressor="vtkZLibDataCompressor"' if compressed else ""
    head = ('<?xml version="1.0"?>\n<VTKFile type="StructuredGrid" version="1.0" '
            'byte_order="LittleEndian" header_type="UInt32"%s>\n'
            '  <StructuredGrid WholeExtent="0 %d 0 %d 0 %d">\n  <Piece Extent="0 %d 0 %d 0 %d">\n'
            % (comp, n - 1, n - 1, n - 1, n - 1, n - 1, n - 1)).encode()
    arrays = [("PointData", 'type="UInt8" Name="Labels"', lab),
              ("Points", 'type="Float32" Name="Points" NumberOfComponents="3"', pts)]
    body, appended, offset = b"", b"", 0
    for section, attrs, data in arrays:
        h, d = block(data)
        if encoding == "binary":
            text = base64.b64encode(h) + base64.b64encode(d) if compressed else base64.b64encode(h + d)
            body += b"    <%s>\n      <DataArray %s format=\"binary\">\n        %s\n      </DataArray>\n    </%s>\n" % (
                section.encode(), attrs.encode(), text, section.encode())
        else:
            chunk = (base64.b64encode(h) + base64.b64encode(d)) if encoding == "base64" else h + d
            if encoding == "base64" and not compressed:
                chunk = base64.b64encode(h + d)
            body += b"    <%s>\n      <DataArray %s format=\"appended\" offset=\"%d\"/>\n    </%s>\n" % (
                section.encode(), attrs.encode(), offset, section.encode())
            appended += chunk
            offset += len(chunk)
    tail = b"  </Piece>\n  </StructuredGrid>\n"
    if encoding != "binary":
        tail += b'  <AppendedData encoding="%s">\n   _' % encoding.encode() + appended + b"\n  </AppendedData>\n"
    return head + body + tail + b"</VTKFile>\n"


def nrrd(fields, data):
    text = "NRRD0004\n" + "".join("%s: %s\n" % kv for kv in fields) + "\n"
    return text.encode() + data


NRRD_OK = [("type", "uchar"), ("dimension", "3"), ("sizes", "4 4 4"), ("encoding", "raw")]
VOXELS = bytes(range(64))


def nifti(version=1, **kw):
    if version == 1:
        h = bytearray(352)
        struct.pack_into("<i", h, 0, 348)
        struct.pack_into("<8h", h, 40, 3, 4, 4, 4, 1, 1, 1, 1)
        struct.pack_into("<h", h, 70, kw.get("datatype", 2))
        struct.pack_into("<h", h, 72, kw.get("bitpix", 8))
        struct.pack_into("<8f", h, 76, *kw.get("pixdim", [1] * 8))
        struct.pack_into("<f", h, 108, kw.get("vox_offset", 352.0))
        struct.pack_into("<f", h, 112, kw.get("scl_slope", 1.0))
        struct.pack_into("<f", h, 116, kw.get("scl_inter", 0.0))
        h[344:348] = kw.get("magic", b"n+1\0")
    else:
        h = bytearray(544)
        struct.pack_into("<i", h, 0, 540)
        h[4:12] = kw.get("magic", b"n+2\0\r\n\x1a\n")
        struct.pack_into("<h", h, 12, kw.get("datatype", 2))
        struct.pack_into("<h", h, 14, kw.get("bitpix", 8))
        struct.pack_into("<8q", h, 16, 3, 4, 4, 4, 1, 1, 1, 1)
        struct.pack_into("<8d", h, 104, *kw.get("pixdim", [1] * 8))
        struct.pack_into("<q", h, 168, int(kw.get("vox_offset", 544)))
        struct.pack_into("<d", h, 176, kw.get("scl_slope", 1.0))
        struct.pack_into("<d", h, 184, kw.get("scl_inter", 0.0))
    return bytes(h) + VOXELS * (max(kw.get("bitpix", 8), 8) // 8)


def meta(fields, data=VOXELS):
    base = [("ObjectType", "Image"), ("NDims", "3"), ("DimSize", "4 4 4"),
            ("ElementType", "MET_UCHAR")]
    text = "".join("%s = %s\n" % kv for kv in base + fields)
    return text.encode() + data


# ---------------------------------------------------------------------------- the classes
def flips(data, region, count, seed, chars):
    """`count` copies of `data`, each with one byte in [region) set to one of `chars`."""
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        b = bytearray(data)
        at = rng.randrange(*region)
        b[at] = rng.choice(chars)
        out.append(bytes(b))
    return out


def vts_cases():
    cases = []
    bad = b"!*#$%&-_.:;?@^`~\x00\x01\x7f\xff"
    for encoding in ("binary", "base64"):
        for compressed in (False, True):
            seed = vts(encoding, compressed)
            lo = seed.index(b"_") + 1 if encoding == "base64" else seed.index(b'format="binary">') + 25
            hi = seed.index(b"</AppendedData") - 4 if encoding == "base64" else seed.rindex(b"</DataArray") - 10
            for n, data in enumerate(flips(seed, (lo, hi), 15, len(cases), bad)):
                cases.append(("vts-%s-%d-char%d" % (encoding, compressed, n), {"in.vts": data}))
    for compressed in (False, True):
        seed = vts("raw", compressed)
        for cut in range(1, 300, 15):
            cases.append(("vts-raw%d-cut%d" % (compressed, cut), {"in.vts": seed[:-cut - 30]}))
    seed = vts("raw", False)
    for n, (old, new) in enumerate([(b'offset="0"', b'offset="-5"'), (b'offset="0"', b'offset="1e30"'),
                                    (b'Extent="0 3 0 3 0 3"', b'Extent="0 3 0 3 0 9"'),
                                    (b'NumberOfComponents="3"', b'NumberOfComponents="2"'),
                                    (b"   _", b"   X"), (b'header_type="UInt32"', b'header_type="UInt64"'),
                                    (b'Extent="0 3 0 3 0 3"', b'Extent="0 3 0 3 0 -9"'),
                                    (b'Extent="0 3 0 3 0 3"', b'Extent="0 3 0 3 0 999999999"')]):
        cases.append(("vts-field%d" % n, {"in.vts": seed.replace(old, new, 1)}))
    return [(name, files, ["deform", "in.vts", "-o", "out.vts", "--moves", "m.txt"]) for name, files in cases]


def nrrd_cases():
    cases = []
    g = gzip.compress(VOXELS)
    gz = [kv if kv[0] != "encoding" else ("encoding", "gzip") for kv in NRRD_OK]
    for n, data in enumerate(flips(g, (10, len(g)), 30, 7, list(range(256)))):
        if data != g:
            cases.append(("nrrd-gzip-byte%d" % n, nrrd(gz, data)))
    for cut in range(1, 20):
        cases.append(("nrrd-gzip-cut%d" % cut, nrrd(gz, g[:-cut])))
    for t, bad in [("uchar", ["256", "-1", "300", "1e3", "0x10", "1.5"]), ("char", ["128", "-129"]),
                   ("short", ["32768", "-32769", "70000"]), ("ushort", ["65536", "-1"]),
                   ("int", ["2147483648", "-2147483649", "99999999999"]), ("uint", ["4294967296", "-1"]),
                   ("float", ["1e39", "-1e39", "1e400"]), ("double", ["1e400", "-1e400"]),
                   ("long long", ["9223372036854775808", "99999999999999999999"]),
                   ("ulonglong", ["18446744073709551616", "-1"])]:
        for v in bad:
            fields = [("type", t), ("dimension", "3"), ("sizes", "2 2 2"), ("encoding", "ascii")]
            values = ["1"] * 8
            values[5] = v
            cases.append(("nrrd-ascii-%s-%s" % (t.replace(" ", ""), v), nrrd(fields, (" ".join(values) + "\n").encode())))
    for n, (key, value) in enumerate([("sizes", "4 4 -4"), ("sizes", "4 4 18446744073709551620"),
                                      ("sizes", "4 4 0"), ("sizes", "4 4"), ("sizes", "99999 99999 99999"),
                                      ("dimension", "0"), ("dimension", "17"), ("type", "quux"),
                                      ("encoding", "bzip2"), ("encoding", "zstd"), ("spacings", "1 0 1"),
                                      ("spacings", "1 nan 1"), ("spacings", "1 -1 1"),
                                      ("data file", "missing.raw"), ("data file", "/dev/zero"),
                                      ("space directions", "(1,0,0) (0,0,0) (0,0,1)"),
                                      ("space origin", "(inf,0,0)"), ("byte skip", "-7"),
                                      ("data file", "LIST"), ("data file", "f%d.raw 1 99999999 1")]):
        fields = [kv for kv in NRRD_OK if kv[0] != key] + [(key, value)]
        if key == "space directions":
            fields.append(("space", "left-posterior-superior"))
        cases.append(("nrrd-field%d" % n, nrrd(fields, VOXELS)))
    for cut in (1, 10, 63):
        cases.append(("nrrd-raw-cut%d" % cut, nrrd(NRRD_OK, VOXELS[:-cut])))
    return [(name, {"in.nrrd": data}, ["info", "in.nrrd"]) for name, data in cases]


def nifti_cases():
    cases = []
    for version in (1, 2):
        head = 352 if version == 1 else 544
        for vo in (0, 4, 100, 348, head - 1, head + 0.5, -352, 1e12):
            cases.append(("nii%d-vox_offset-%g" % (version, vo), nifti(version, vox_offset=vo)))
        for magic in ([b"ni1\0", b"xx1\0", b"\0\0\0\0", b"n+2\0"] if version == 1 else
                      [b"ni2\0\r\n\x1a\n", b"n+1\0\0\0\0\0", b"\0" * 8, b"n+2\0xxxx"]):
            cases.append(("nii%d-magic-%s" % (version, magic[:3].hex()), nifti(version, magic=magic)))
        for dt, bp in [(4, 8), (2, 16), (16, 8), (64, 32), (512, 8), (8, 64), (2, 0), (2, -8), (2, 7)]:
            cases.append(("nii%d-bitpix%d-datatype%d" % (version, bp, dt), nifti(version, datatype=dt, bitpix=bp)))
        for slope in (float("nan"), float("inf"), float("-inf")):
            cases.append(("nii%d-scl_slope-%s" % (version, slope), nifti(version, scl_slope=slope)))
        cases.append(("nii%d-scl_inter-nan" % version, nifti(version, scl_inter=float("nan"))))
        for axis in (1, 2, 3):
            for v in (0.0, float("nan"), float("inf")):
                p = [1.0] * 8
                p[axis] = v
                cases.append(("nii%d-pixdim%d-%s" % (version, axis, v), nifti(version, pixdim=p)))
        seed = nifti(version)
        for cut in (1, 30, 64, 200, head - 3):
            cases.append(("nii%d-cut%d" % (version, cut), seed[:-cut]))
    g = gzip.compress(nifti(1), compresslevel=0)
    for n, data in enumerate(flips(g, (len(g) - 40, len(g) - 8), 12, 3, list(range(256)))):
        if data != g:
            cases.append(("nii-gz-byte%d" % n, data))
    return [(name, {"in.nii.gz" if "gz" in name else "in.nii": data},
             ["info", "in.nii.gz" if "gz" in name else "in.nii"]) for name, data in cases]


def metaimage_cases():
    cases = []
    for n, (key, value) in enumerate([("DimSize", "4 4 -4"), ("DimSize", "4 4 0"), ("DimSize", "4 4 18446744073709551620"),
                                      ("DimSize", "99999 99999 99999"), ("ElementSpacing", "1 0 1"),
                                      ("ElementSpacing", "1 nan 1"), ("ElementSpacing", "-1 1 1"),
                                      ("Offset", "inf 0 0"), ("TransformMatrix", "1 0 0 0 0 0 0 0 1"),
                                      ("ElementType", "MET_QUUX"), ("NDims", "0"), ("NDims", "9")]):
        fields = [kv for kv in [("ObjectType", "Image"), ("NDims", "3"), ("DimSize", "4 4 4"),
                                ("ElementType", "MET_UCHAR")] if kv[0] != key] + [(key, value)]
        cases.append(("mha-field%d" % n, "".join("%s = %s\n" % kv for kv in fields).encode() +
                      b"ElementDataFile = LOCAL\n" + VOXELS))
    for cut in (1, 20, 63):
        cases.append(("mha-cut%d" % cut, meta([("ElementDataFile", "LOCAL")], VOXELS[:-cut])))
    z = zlib.compress(VOXELS)
    for n, data in enumerate(flips(z, (2, len(z)), 25, 11, list(range(256)))):
        if data != z:
            cases.append(("mha-zlib-byte%d" % n, meta([("CompressedData", "True"), ("ElementDataFile", "LOCAL")], data)))
    for cut in (1, 4, 10):
        cases.append(("mha-zlib-cut%d" % cut, meta([("CompressedData", "True"), ("ElementDataFile", "LOCAL")], z[:-cut])))
    for name in ("missing.raw", "/dev/null", "LIST"):
        cases.append(("mha-datafile-%s" % name.replace("/", "_"), meta([("ElementDataFile", name)], b"")))
    return [(name, {"in.mha": data}, ["info", "in.mha"]) for name, data in cases]


def moves_cases():
    grid = vts("raw", False)
    cases = []
    for n, line in enumerate(["1 1 1 1e400 1 1", "1 1 1 nan 1 1", "1 1 1 inf 1 1", "1 1 1 1 1",
                              "1 1 1 1 1 1 1", "-1 1 1 1 1 1", "9 1 1 1 1 1", "1 1 99999999999 1 1 1",
                              "1.5 1 1 1 1 1", "a b c d e f", "1 1 1 1e308 1e308 1e308",
                              "1 1 1 \x01 1 1", "1 1 1 1,2 1 1", "1 1 1 --1 1 1",
                              "4294967297 1 1 1 1 1", "1 1 1 1 1 1e-400x", "\xff\xfe"]):
        cases.append(("moves%d" % n, {"in.vts": grid, "m.txt": line.encode("latin-1") + b"\n"}, []))
    cases.append(("moves-long-line", {"in.vts": grid, "m.txt": b"1 " * 5000 + b"\n"}, []))
    for n, table in enumerate(['{"tissues": [{"label": 1, "compression": 1e400}]}', '{"tissues": [',
                               '{"tissues": [{"label": 1e400}]}', '{"tissues": [{"label": -1}]}',
                               '{"tissues": [{"label": 4294967298}]}', '[]', '{"tissues": "x"}',
                               '{"tissues": [{"label": 1, "stretch": 0.5}]}', '\x00',
                               '{"tissues": [{"label": 1, "compression": "0.8"}]}']):
        cases.append(("tissues%d" % n, {"in.vts": grid, "m.txt": MOVE, "t.json": table.encode("latin-1")},
                      ["--labels", "Labels", "--tissues", "t.json"]))
    for n, opt in enumerate([["--relax", "-1"], ["--relax", "1e400"], ["--walls", "0,1,0,1,0"],
                             ["--sphere", "0,0,0,-1"], ["--sphere", "0,0,0,nan"], ["--plane", "0,0,0,0,0,0"],
                             ["--compression", "0"], ["--stretch", "0.5"], ["--shear", "-1"],
                             ["--pinned", "Nope"], ["--labels", "Nope"], ["--stride", "2"]]):
        cases.append(("option%d" % n, {"in.vts": grid, "m.txt": MOVE}, opt))
    return [(name, files, ["deform", "in.vts", "-o", "out.vts", "--moves", "m.txt"] + extra)
            for name, files, extra in cases]


def outputs_cases():
    """Outputs that are inputs, or each other, through links and other spellings."""
    grid = vts("raw", False)
    scan = nrrd(NRRD_OK, VOXELS)
    base = {"in.vts": grid, "m.txt": MOVE, "scan.nrrd": scan}
    cases = []
    deform = ["deform", "in.vts", "--moves", "m.txt", "-o"]
    deform_scan = ["deform", "scan.nrrd", "--moves", "m.txt", "-o"]
    for n, (links, argv) in enumerate([
            ({}, deform + ["in.vts"]), ({}, deform + ["./in.vts"]), ({}, deform + ["sub/../in.vts"]),
            ({"l.vts": "in.vts"}, deform + ["l.vts"]), ({"h.vts": "=in.vts"}, deform + ["h.vts"]),
            ({"ld": "sub"}, deform + ["ld/../in.vts"]), ({"ll.vts": "l2.vts", "l2.vts": "in.vts"}, deform + ["ll.vts"]),
            ({}, deform + ["m.txt"]), ({"lm.vts": "m.txt"}, deform + ["lm.vts"]),
            ({}, deform_scan + ["o.vts", "--deformed-image", "scan.nrrd"]),
            ({}, deform_scan + ["o.vts", "--deformed-image", "sub/../scan.nrrd"]),
            ({"ls.nrrd": "scan.nrrd"}, deform_scan + ["o.vts", "--deformed-image", "ls.nrrd"]),
            ({"hs.nrrd": "=scan.nrrd"}, deform_scan + ["o.vts", "--deformed-image", "hs.nrrd"]),
            ({"lo.nrrd": "o.vts"}, deform_scan + ["o.vts", "--deformed-image", "lo.nrrd"]),
            ({"lo.nrrd": "sub/../o.vts"}, deform_scan + ["o.vts", "--deformed-image", "lo.nrrd"]),
            ({}, ["segment", "scan.nrrd", "--threshold", "0,10,1", "-o", "scan.nrrd"]),
            ({}, ["segment", "scan.nrrd", "--threshold", "0,10,1", "-o", "./sub/../scan.nrrd"]),
            ({"ls.nrrd": "scan.nrrd"}, ["segment", "scan.nrrd", "--threshold", "0,10,1", "-o", "ls.nrrd"]),
            ({"hs.nrrd": "=scan.nrrd"}, ["segment", "scan.nrrd", "--threshold", "0,10,1", "-o", "hs.nrrd"]),
            ({}, deform + ["/dev/null"]), ({}, deform + ["sub"]), ({}, deform + ["missing/o.vts"]),
            ({}, deform + ["o.nii"]), ({}, deform + ["x" * 300 + ".vts"]),
            ({}, ["segment", "scan.nrrd", "--threshold", "0,10,1", "-o", "x" * 252 + ".nhdr"]),
            ({"fifo.vts": "|"}, deform + ["fifo.vts"])]):
        cases.append(("output%d" % n, dict(base), links, argv))
    return cases


# ---------------------------------------------------------------------------- third re-test
def dicom_element(group, elem, vr, value, implicit=False):
    if isinstance(value, str):
        value = value.encode()
        if len(value) % 2:
            value += b"\0" if vr == "UI" else b" "
    if len(value) % 2:
        value += b"\0"
    if implicit and group != 2:
        return struct.pack("<HHI", group, elem, len(value)) + value
    if vr in ("OB", "OW", "SQ", "UN", "UT"):
        return struct.pack("<HH2sHI", group, elem, vr.encode(), 0, len(value)) + value
    return struct.pack("<HH2sH", group, elem, vr.encode(), len(value)) + value


def dicom_slice(z, rows=4, cols=4, bits=8, spacing="0.8\\0.9", iop="1\\0\\0\\0\\1\\0", implicit=False,
                bits_said=None, rows_said=None, thickness=1.5):
    """One CT slice of a 4-slice series (Part 10, explicit or implicit VR little endian)."""
    def e(g, n, vr, v):
        return dicom_element(g, n, vr, v, implicit)
    us = lambda v: struct.pack("<H", v)
    sop = "1.2.826.0.1.3680043.9.7.%d" % (z + 1)
    meta = (e(2, 1, "OB", b"\0\1") + e(2, 2, "UI", "1.2.840.10008.5.1.4.1.1.2") + e(2, 3, "UI", sop)
            + e(2, 0x10, "UI", "1.2.840.10008.1.2" if implicit else "1.2.840.10008.1.2.1")
            + e(2, 0x12, "UI", "1.2.826.0.1.3680043.9.7"))
    meta = e(2, 0, "UL", struct.pack("<I", len(meta))) + meta
    pixels = bytes((i * 7 + z) % 256 for i in range(rows * cols * bits // 8))
    ds = (e(8, 0x16, "UI", "1.2.840.10008.5.1.4.1.1.2") + e(8, 0x18, "UI", sop) + e(8, 0x60, "CS", "CT")
          + e(0x10, 0x10, "PN", "Sweep^Phantom") + e(0x20, 0xD, "UI", "1.2.826.0.1.3680043.9.7.1")
          + e(0x20, 0xE, "UI", "1.2.826.0.1.3680043.9.7.2") + e(0x20, 0x13, "IS", str(z + 1))
          + e(0x20, 0x32, "DS", "0\\0\\%g" % (thickness * z)) + e(0x20, 0x37, "DS", iop)
          + e(0x28, 2, "US", us(1)) + e(0x28, 4, "CS", "MONOCHROME2")
          + e(0x28, 0x10, "US", us(rows if rows_said is None else rows_said)) + e(0x28, 0x11, "US", us(cols))
          + e(0x28, 0x30, "DS", spacing) + e(0x28, 0x100, "US", us(bits if bits_said is None else bits_said))
          + e(0x28, 0x101, "US", us(bits)) + e(0x28, 0x102, "US", us(bits - 1)) + e(0x28, 0x103, "US", us(0))
          + e(0x7FE0, 0x10, "OB" if bits == 8 else "OW", pixels))
    return b"\0" * 128 + b"DICM" + meta + ds


def dicom_cases():
    """DICOM folders: pixel data against its header, cut slices, pixel spacing, mixed slices."""
    cases = []

    def series(implicit=False, edit=None, **kw):
        files = {}
        for z in range(4):
            files["ser/s%02d.dcm" % z] = dicom_slice(z, implicit=implicit, **kw)
        if edit:
            edit(files)
        return files

    for implicit in (False, True):
        tag = "imp" if implicit else "exp"
        for z in range(4):
            for said in (16, 32, 1, 0):
                def bits(files, z=z, said=said, implicit=implicit):
                    files["ser/s%02d.dcm" % z] = dicom_slice(z, implicit=implicit, bits_said=said)
                cases.append(("dcm-%s-bits%d-slice%d" % (tag, said, z), series(implicit, bits)))
        for rows in (30000, 65535, 5, 0):
            cases.append(("dcm-%s-rows%d" % (tag, rows), series(implicit, rows_said=rows)))
        good = dicom_slice(2, implicit=implicit)
        for cut in [132, 140, 160] + [int(len(good) * f / 20) for f in range(7, 20)] + [len(good) - 1]:
            def cutter(files, cut=cut, good=good):
                files["ser/s02.dcm"] = good[:cut]
            cases.append(("dcm-%s-cut%d" % (tag, cut), series(implicit, cutter)))
        for z in (0, 3):  # the first and last slices: no gap shows them
            def cut_end(files, z=z, implicit=implicit):
                b = dicom_slice(z, implicit=implicit)
                files["ser/s%02d.dcm" % z] = b[:len(b) // 2]
            cases.append(("dcm-%s-cut-end%d" % (tag, z), series(implicit, cut_end)))
        for sp in ("0\\0.9", "-1\\0.9", "nan\\0.9", "inf\\1", "0.8", "0.8\\0", "a\\b", "1e400\\1"):
            cases.append(("dcm-%s-spacing-%s" % (tag, sp.replace("\\", "_")), series(implicit, spacing=sp)))
        for other in ("0\\1\\0\\1\\0\\0", "1\\0\\0\\0\\0\\1", "0.7071\\0.7071\\0\\0\\0\\1"):
            def orient(files, other=other, implicit=implicit):
                files["ser/s02.dcm"] = dicom_slice(2, implicit=implicit, iop=other)
            cases.append(("dcm-%s-orient-%s" % (tag, other.replace("\\", "_")), series(implicit, orient)))
        for other in ("0.7\\0.9", "0.8\\1.8", "1.6\\1.8"):
            def spacing(files, other=other, implicit=implicit):
                files["ser/s01.dcm"] = dicom_slice(1, implicit=implicit, spacing=other)
            cases.append(("dcm-%s-mixed-spacing-%s" % (tag, other.replace("\\", "_")), series(implicit, spacing)))
    # Unknown VRs (GDCM asserts on one in the file meta group).
    good = dicom_slice(2)
    for tag in (b"\x02\x00\x10\x00", b"\x02\x00\x12\x00", b"\x02\x00\x02\x00", b"\x28\x00\x10\x00",
                b"\x20\x00\x37\x00", b"\xe0\x7f\x10\x00"):
        for vr in (b"QI", b"\0\0", b"ui", b"  "):
            at = good.index(tag) + 4
            bad = good[:at] + vr + good[at + 2:]

            def swap(files, bad=bad):
                files["ser/s02.dcm"] = bad
            cases.append(("dcm-vr-%s-%s" % (tag[:4].hex(), vr.hex()), series(False, swap)))
    out = []
    for name, files in cases:
        out.append((name, files, ["info", "ser"]))
        if name.endswith("rows30000") or "bits16" in name:
            # the run that ran out of memory: segment after info said yes
            out.append((name + "-segment", files, ["segment", "ser", "--threshold", "0,10,1", "-o", "l.nrrd"]))
    return out


def vti(origin="0 0 0", spacing="1 1 1", direction=None):
    d = ' Direction="%s"' % direction if direction else ""
    return ('<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian">\n'
            '<ImageData WholeExtent="0 2 0 2 0 2" Origin="%s" Spacing="%s"%s>\n<Piece Extent="0 2 0 2 0 2">\n'
            '<PointData><DataArray type="UInt8" Name="Labels" format="ascii">%s</DataArray></PointData>\n'
            '</Piece>\n</ImageData>\n</VTKFile>\n' % (origin, spacing, d, " ".join(["1"] * 27))).encode()


def vti_cases():
    """.vti geometry (VTK reads "nan" as the default spacing 1) and base64 '=' padding."""
    cases = []
    bad = ["nan", "-nan", "inf", "-inf", "0", "-1", "1e400", "x", "0x", ""]
    for axis in range(3):
        for v in bad:
            s = ["1", "1", "1"]
            s[axis] = v
            cases.append(("vti-spacing%d-%s" % (axis, v or "empty"), {"in.vti": vti(spacing=" ".join(s))}))
            if v not in ("0", "-1"):
                o = ["0", "0", "0"]
                o[axis] = v
                cases.append(("vti-origin%d-%s" % (axis, v or "empty"), {"in.vti": vti(origin=" ".join(o))}))
    for n, d in enumerate(["1 0 0 0 1 0 0 0 0", "1 0 0 1 0 0 0 0 1", "0 0 0 0 0 0 0 0 0", "1 0 0 0 nan 0 0 0 1",
                           "1 0 0 0 1 0 0 0", "1 0 0 0 1 0 0 0 inf"]):
        cases.append(("vti-direction%d" % n, {"in.vti": vti(direction=d)}))
    for n, s in enumerate(["1 1", "1 1 1 1", "1,1,1"]):
        cases.append(("vti-spacing-count%d" % n, {"in.vti": vti(spacing=s)}))
    out = [(name, dict(files, **{"m.txt": MOVE}), ["deform", "in.vti", "-o", "out.vts", "--moves", "m.txt"])
           for name, files in cases]
    # '=' ending a group inside an uncompressed appended array's base64 stream.
    seed = vts("base64", False)
    start = seed.index(b"   _") + 4
    first = int(seed[seed.index(b'offset="', seed.index(b"<Points")) + 8:].split(b'"')[0])
    for at in range(3, 400, 8):
        if at + 1 == first or at + 1 >= len(seed) - start:
            continue
        b = bytearray(seed)
        if b[start + at] in b"=<":
            continue
        b[start + at] = ord("=")
        out.append(("vts-b64-pad%d" % at, {"in.vts": bytes(b), "m.txt": MOVE},
                    ["deform", "in.vts", "-o", "out.vts", "--moves", "m.txt"]))
    return out


def third_metaimage_cases():
    """MetaImage HeaderSize, CompressedDataSize and BinaryData (second re-test's findings)."""
    cases = []
    z = zlib.compress(VOXELS)
    for hs in ("5000", "176", "120", "64", "-2", "-7", "1.5", "x", "99999999999999999999"):
        cases.append(("mha-headersize-%s" % hs, {"in.mha": meta([("HeaderSize", hs), ("ElementDataFile", "LOCAL")])}))
    for hs in ("30", "60", "64", "1000"):
        cases.append(("mhd-headersize-%s" % hs, {"in.mhd": meta([("HeaderSize", hs), ("ElementDataFile", "d.raw")], b""),
                                                 "d.raw": b"x" * 20 + VOXELS}))
    for cds in ("0", "-1", "x", "1.5", str(len(z) + 100), "1", "3"):
        cases.append(("mha-cds-%s" % cds, {"in.mha": meta([("CompressedData", "True"), ("CompressedDataSize", cds),
                                                           ("ElementDataFile", "LOCAL")], z)}))
    for n, data in enumerate([bytes(range(200, 256)) + bytes(8), VOXELS, b"\x01\x02\x03" * 30,
                              b"1 2 3", b"1 " * 63, b"300 " * 64, b"-1 " * 64, b"1.5 " * 64, b"nan " * 64,
                              (b"1 " * 63) + b"\xff"]):
        cases.append(("mha-text%d" % n, {"in.mha": meta([("BinaryData", "False"), ("ElementDataFile", "LOCAL")], data)}))
    for pattern in ("s%d.raw 14 10 16", "s%d.raw 10 14 -1", "s%d.raw 0 0 0"):
        cases.append(("mhd-pattern-%s" % pattern.replace(" ", "_").replace("%", ""),
                      {"in.mhd": meta([("ElementDataFile", pattern)], b"")}))
    return [(name, files, ["info", name.startswith("mhd") and "in.mhd" or "in.mha"]) for name, files in cases]


def third_nifti_cases():
    """NIfTI extensions that run into the voxels, or are not in blocks of 16 bytes."""
    cases = []
    for esize in (48, 64, 1024, 2 ** 31 - 16, 8, 20, 0, -16):
        h = bytearray(nifti(1)[:352])
        struct.pack_into("<f", h, 108, 384.0)
        h[348] = 1
        ext = struct.pack("<ii", esize, 4) + b"x" * 24
        cases.append(("nii-ext-esize%d" % esize, bytes(h) + ext + VOXELS))
    return [(name, {"in.nii": data}, ["info", "in.nii"]) for name, data in cases]


def third_cases():
    return third_metaimage_cases() + third_nifti_cases()


# ---------------------------------------------------------------------------- running
def digest(folder):
    out = {}
    for root, dirs, files in os.walk(folder):
        for f in dirs + files:
            p = os.path.join(root, f)
            rel = os.path.relpath(p, folder)
            if os.path.islink(p):
                out[rel] = "link:" + os.readlink(p)
            elif os.path.isfile(p) and not stat_fifo(p):
                with open(p, "rb") as fh:
                    out[rel] = hashlib.sha1(fh.read()).hexdigest()
            else:
                out[rel] = "other"
    return out


def stat_fifo(p):
    import stat
    return stat.S_ISFIFO(os.stat(p).st_mode)


def run(case):
    name, files, links, argv = case
    work = tempfile.mkdtemp(prefix="chainmail-sweep-")
    try:
        os.mkdir(os.path.join(work, "sub"))
        for f, data in files.items():
            os.makedirs(os.path.dirname(os.path.join(work, f)), exist_ok=True)
            with open(os.path.join(work, f), "wb") as fh:
                fh.write(data)
        for link, target in links.items():
            p = os.path.join(work, link)
            if target == "|":
                os.mkfifo(p)
            elif target == "@":
                os.symlink(work, p)
            elif target.startswith("="):
                os.link(os.path.join(work, target[1:]), p)
            else:
                os.symlink(target, p)
        before = digest(work)
        try:
            r = subprocess.run([EXE] + argv, cwd=work, capture_output=True, timeout=30,
                               env=dict(os.environ, TMPDIR=os.path.join(work, "sub")))
        except subprocess.TimeoutExpired:
            return "%s: timed out" % name
        problems = []
        err = r.stderr.decode("utf-8", "replace")
        if os.environ.get("SWEEP_SHOW"):
            print("%-28s %s" % (name, err.strip()[:230]))
        lines = err.split("\n")
        if lines and lines[-1] == "":
            lines.pop()
        while len(lines) > 1 and lines[0].startswith("chainmail: warning: "):
            lines.pop(0)
        if r.returncode < 0 or r.returncode > 128:
            problems.append("killed by signal %d" % (-r.returncode if r.returncode < 0 else r.returncode - 128))
        elif r.returncode not in (1, 2):
            problems.append("exit %d" % r.returncode)
        if len(lines) != 1 or not lines[0].startswith("chainmail: "):
            problems.append("stderr %r" % err[:300])
        elif any(ord(c) < 0x20 for c in lines[0]):
            problems.append("control characters in %r" % lines[0][:200])
        after = digest(work)
        for f, h in before.items():
            if after.get(f) != h:
                problems.append("%s changed" % f)
        for f in after:
            if f not in before:
                problems.append("left %s" % f)
        return "%s: %s (%s)" % (name, "; ".join(problems), " ".join(argv)[:120]) if problems else None
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main():
    classes = {"vts": vts_cases, "nrrd": nrrd_cases, "nifti": nifti_cases,
               "metaimage": metaimage_cases, "moves": moves_cases, "outputs": outputs_cases,
               "dicom": dicom_cases, "vti": vti_cases, "third": third_cases}
    args = sys.argv[2:]
    every = 1
    if "--every" in args:  # a deterministic subset (sanitizer builds run every 4th case)
        at = args.index("--every")
        every = int(args[at + 1])
        del args[at:at + 2]
    chosen = args or list(classes)
    failures, total = [], 0
    for c in chosen:
        cases = classes[c]()
        cases = [x if len(x) == 4 else (x[0], x[1], {}, x[2]) for x in cases][::every]
        total += len(cases)
        with ThreadPoolExecutor(max_workers=2) as pool:
            found = [f for f in pool.map(run, cases) if f]
        print("%s: %d cases, %d not refused as promised" % (c, len(cases), len(found)))
        failures += found
    for f in failures:
        print("FAIL " + f)
    print("%d cases, %d failures" % (total, len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
