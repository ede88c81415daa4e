#!/usr/bin/env python3
"""Writes the small hostile scans of Testing/Data/Hostile (issue 12). Each is a case the
chainmail tool must refuse with one line naming the problem; TestChainMailHardening.cxx lists
the phrase it expects for each. Run in this folder: python3 make_hostile.py"""
import os
import struct
import zlib

DIMS = (4, 4, 3)
N = 4 * 4 * 3
DATA = struct.pack('<%dh' % N, *range(N))


def nrrd(name, fields='spacings: 1 1 1', raw=DATA, enc='raw', typ='short', sizes='4 4 3'):
    head = ('NRRD0004\ntype: %s\ndimension: 3\nsizes: %s\n%s\nendian: little\n'
            'encoding: %s\n\n' % (typ, sizes, fields, enc))
    open(name, 'wb').write(head.encode() + raw)


META = ('ObjectType = Image\nNDims = 3\nDimSize = %s\nElementType = MET_SHORT\n'
        'ElementSpacing = %s\n')


def mha(name, payload=DATA, dims='4 4 3', spacing='1 1 1', extra='',
        data='LOCAL'):
    head = META % (dims, spacing) + extra + 'ElementDataFile = %s\n' % data
    open(name, 'wb').write(head.encode() + payload)


def nii(name, sizeof=348, pixdim=(1, 1, 1), cut=0, dims=(4, 4, 3), srow=None):
    h = bytearray(348)
    struct.pack_into('<i', h, 0, sizeof)
    struct.pack_into('<8h', h, 40, 3, *dims, 1, 1, 1, 1)
    struct.pack_into('<h', h, 70, 4)   # datatype int16
    struct.pack_into('<h', h, 72, 16)  # bitpix
    struct.pack_into('<8f', h, 76, 1, *pixdim, 1, 1, 1, 1)
    struct.pack_into('<f', h, 108, 352.0)
    struct.pack_into('<f', h, 112, 1.0)
    if srow is not None:  # sform_code 1 and srow_x, srow_y, srow_z
        struct.pack_into('<h', h, 254, 1)
        struct.pack_into('<12f', h, 280, *srow)
    h[344:348] = b'n+1\0'
    b = bytes(h) + b'\0' * 4 + DATA
    open(name, 'wb').write(b[:len(b) - cut])


nrrd('spacing-zero.nrrd', 'spacings: 0 1 1')
nrrd('spacing-nan.nrrd', 'spacings: nan 1 1')
nrrd('spacing-negative.nrrd', 'spacings: -1 1 1')
nrrd('spacing-absurd.nrrd', 'spacings: 1e300 1 1')
nrrd('direction-singular.nrrd', 'space: left-posterior-superior\n'
     'space directions: (1,0,0) (1,0,0) (0,0,1)')
nrrd('direction-nan.nrrd', 'space: left-posterior-superior\n'
     'space directions: (nan,0,0) (0,1,0) (0,0,1)')
nrrd('gzip-huge-claim.nrrd', 'spacings: 1 1 1', raw=zlib.compress(b'\0' * 1000),
     enc='gzip', sizes='2000 2000 1000')
nrrd('control-chars.nrrd', 'spacings: 1 1 1', typ='sh\x1b[31mort')
mha('spacing-zero.mha', spacing='0 1 1')
mha('spacing-text.mha', spacing='abc 1 1')
comp = zlib.compress(DATA)
mha('compressed-garbage.mha', b'\x78\x9c' + bytes((i * 37 + 11) % 256 for i in range(len(comp) - 2)),
    extra='CompressedData = True\nCompressedDataSize = %d\n' % len(comp))
mha('compressed-short.mha', comp[:len(comp) // 2],
    extra='CompressedData = True\nCompressedDataSize = %d\n' % (len(comp) // 2))
big = zlib.compress(b'\0' * 100000)
mha('compressed-huge-claim.mha', big, dims='1500 1500 1000',
    extra='CompressedData = True\nCompressedDataSize = %d\n' % len(big))
open('list-slice0.raw', 'wb').write(DATA[:32])
open('list-slice2.raw', 'wb').write(DATA[64:])
open('list-missing.mhd', 'w').write(META % ('4 4 3', '1 1 1') + 'ElementDataFile = LIST 2D\n'
                                    'list-slice0.raw\nlist-slice1.raw\nlist-slice2.raw\n')
open('list-short.mhd', 'w').write(META % ('4 4 3', '1 1 1') + 'ElementDataFile = LIST 2D\n'
                                  'list-slice0.raw\nlist-slice0.raw\nmissing-half.raw\n')
open('missing-half.raw', 'wb').write(DATA[:10])
nii('pixdim-zero.nii', pixdim=(0, 1, 1))
nii('pixdim-nan.nii', pixdim=(float('nan'), 1, 1))
nii('header-size-corrupt.nii', sizeof=349, cut=40)
nii('truncated.nii', cut=40)
nii('dim-zero.nii', dims=(4, 4, 0))
nii('srow-nan.nii', srow=(float('nan'), 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0))
