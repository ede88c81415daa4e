#!/usr/bin/env python3
"""Write the head phantom of ChainMailScanBenchmarks.cxx as a CT-like scan, for timing the
general path through the CLI (Documentation/Performance.md, issue 10).

256 x 256 x 108 int16 voxels of 0.96 x 0.96 x 1.5 mm: air (-1000 HU) outside an ellipsoid
of semi-axes 100, 115, 75 mm; 5 mm of scalp (40 HU), 6 mm of skull (1000 HU), brain
(40 HU). Also writes tissues.json (soft tissue 0.7/1.4/0.25, bone rigid) and movesS.txt for
stride S = 1 and 2: the issue's drag, 16 steps of 0.5 mm of the outermost soft element of
the middle row, outward (-x). Pure Python (no numpy); about 10 s.

Usage: make_head_phantom.py OUTDIR, then in OUTDIR:
  chainmail segment head.mha -o labels.nrrd --threshold -300,300,1 --threshold 300,4000,3
  chainmail deform head.mha --labels labels.nrrd --tissues tissues.json --moves moves1.txt \
    --stride 1 -o out.vts --stats
Add --pin-labels 3 to anchor the skull (issue 14): the scalp then stops against it instead
of dragging the whole head (Documentation/Performance.md, "Anchored tissues").
"""
import array
import math
import os
import sys

NX, NY, NZ = 256, 256, 108
SPACING = (0.96, 0.96, 1.5)
SEMI = (100.0, 115.0, 75.0)


def depth(i, j, k):
    """Depth below the ellipsoid's surface in mm (negative outside)."""
    r2 = 0.0
    for idx, s, n, a in ((i, SPACING[0], NX, SEMI[0]), (j, SPACING[1], NY, SEMI[1]),
                         (k, SPACING[2], NZ, SEMI[2])):
        q = (idx * s - 0.5 * (n - 1) * s) / a
        r2 += q * q
    return (1.0 - math.sqrt(r2)) * 100.0


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    hu = array.array('h')
    for k in range(NZ):
        for j in range(NY):
            for i in range(NX):
                d = depth(i, j, k)
                hu.append(-1000 if d < 0 else (1000 if 5 <= d < 11 else 40))
    if sys.byteorder != 'little':
        hu.byteswap()
    tmp = os.path.join(out, 'head.mha.tmp')
    with open(tmp, 'wb') as f:
        f.write(("ObjectType = Image\nNDims = 3\nBinaryData = True\n"
                 "BinaryDataByteOrderMSB = False\nCompressedData = False\nOffset = 0 0 0\n"
                 "ElementSpacing = %g %g %g\nDimSize = %d %d %d\nElementType = MET_SHORT\n"
                 "ElementDataFile = LOCAL\n" % (SPACING + (NX, NY, NZ))).encode())
        f.write(hu.tobytes())
    os.replace(tmp, os.path.join(out, 'head.mha'))
    with open(os.path.join(out, 'tissues.json'), 'w') as f:
        f.write('{ "tissues": [\n'
                '  { "label": 1, "name": "soft tissue", "compression": 0.7, "stretch": 1.4,'
                ' "shear": 0.25 },\n'
                '  { "label": 3, "name": "bone", "compression": 1.0, "stretch": 1.0,'
                ' "shear": 0.0 } ] }\n')
    for stride in (1, 2):
        jj = ((NY + stride - 1) // stride) // 2
        kk = ((NZ + stride - 1) // stride) // 2
        gi = next(i for i in range((NX + stride - 1) // stride)
                  if depth(i * stride, jj * stride, kk * stride) >= 0)
        x0, y0, z0 = gi * stride * SPACING[0], jj * stride * SPACING[1], kk * stride * SPACING[2]
        with open(os.path.join(out, 'moves%d.txt' % stride), 'w') as f:
            for s in range(1, 17):
                f.write('%d %d %d %.6f %.6f %.6f\n' % (gi, jj, kk, x0 - 0.5 * s, y0, z0))


if __name__ == '__main__':
    main()
