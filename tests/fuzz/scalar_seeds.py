"""Small valid NRRD, MetaImage and binvox files for fuzz_scalar (python3 scalar_seeds.py OUTDIR)."""
import gzip, os, struct, sys, zlib

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
d = struct.pack("<60h", *range(-30, 30))
seeds = {
    "a.nrrd": b"NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nendian: little\n"
              b"space directions: (-0.5,0,0) (0,0.5,0) (0,0,0.5)\nspace origin: (1,2,3)\nbyte skip: 0\n\n" + d,
    "b.nrrd": b"NRRD0005\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: big\nencoding: gzip\nspacings: 1 1 1\n\n"
              + gzip.compress(struct.pack(">8f", *range(8))),
    "c.mha": b"ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\nElementSpacing = 1 1 1\n"
             b"Offset = 1 2 3\nTransformMatrix = 1 0 0 0 -1 0 0 0 1\nCompressedData = True\nElementDataFile = LOCAL\n"
             + zlib.compress(d),
    "d.mha": b"ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementType = MET_USHORT\nBinaryDataByteOrderMSB = True\n"
             b"HeaderSize = -1\nElementDataFile = LOCAL\nxx" + d,
    "e.binvox": b"#binvox 1\ndim 4 3 2\ntranslate -1 0.5 2\nscale 2\ndata\n" + bytes([0, 5, 1, 10, 0, 255][:4] + [0, 9]),
}
for name, data in seeds.items():
    open(os.path.join(out, name), "wb").write(data)
