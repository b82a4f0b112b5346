#!/usr/bin/env python3
"""cgv_seeds.py OUTDIR: small valid cg volume streams (doc/volume-format.md)
as seeds for fuzz_cgv: empty, one sparse leaf, a full leaf, tiles."""
import os, struct, sys, zlib

def stream(nodes, leaves, name=b"seed", voxel=0.5, bg=1.0, cls=1):
    body = b""
    for origin, tiles in nodes:
        mask = [0] * 8
        vals = b""
        for s, v in sorted(tiles.items()):
            mask[s >> 6] |= 1 << (s & 63)
        for s in sorted(tiles):
            vals += struct.pack("<f", tiles[s])
        body += struct.pack("<3i", *origin) + struct.pack("<8Q", *mask) + vals
    for origin, enc, active, values in leaves:
        amask = [0] * 8
        for o in active:
            amask[o >> 6] |= 1 << (o & 63)
        body += struct.pack("<3i", *origin) + bytes([enc]) + struct.pack("<8Q", *amask)
        if enc == 1:
            body += struct.pack("<8Q", *([0] * 8)) + b"".join(struct.pack("<f", values[o]) for o in sorted(active))
        else:
            body += b"".join(struct.pack("<f", values.get(o, bg)) for o in range(512))
    head = struct.pack("<ddddfIIIII", voxel, 0.0, 1.0, -2.0, bg, cls, len(nodes), len(leaves), len(name), 0) + name
    total = 8 + 8 + len(head) + len(body) + 4
    data = b"CGVOL1\n\0" + struct.pack("<Q", total) + head + body
    return data + struct.pack("<I", zlib.crc32(data) & 0xffffffff)

out = sys.argv[1]
os.makedirs(out, exist_ok=True)
seeds = {
    "empty.cgv": stream([], []),
    "sparse.cgv": stream([((0, 0, 0), {})], [((0, 0, 0), 1, [0, 83, 511], {0: 0.25, 83: -0.5, 511: 0.75})]),
    "full.cgv": stream([((-64, 0, 64), {5: -1.0, 130: 0.5})],
                       [((-64, 0, 64), 0, [1, 2], {1: 0.1, 2: 0.2, 300: 7.0}), ((-56, 8, 64), 1, [9], {9: 0.0})]),
}
for k, v in seeds.items():
    open(os.path.join(out, k), "wb").write(v)
