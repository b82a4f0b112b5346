#!/usr/bin/python3
"""csg_inputs.py - the input pairs of tests/bench/csg.sh, written into DIR.

    /usr/bin/python3 tests/bench/csg_inputs.py DIR [--bunny PATH] [--cases "c1 c2 .."]

Cases (each one a pair NAME_a.ply, NAME_b.ply, binary little-endian PLY,
float32 positions, triangles as uchar/int lists, outward-facing):

  sphere20k   two UV spheres of radius 1, 142 x 71 (19,880 triangles each);
              B's centre at (0.6, 0.05, 0.03) and B rotated 7 degrees about
              (1, 2, 3), so no vertex or edge of one lies on the other
  sphere500k  the same with 708 x 354 (499,848 triangles each)
  cubecyl     the cube [-1,1]^3 (12 triangles) and a cylinder of radius 0.45,
              256 sides (1,024 triangles), axis along z tilted 3 degrees,
              from z = -1.6 to 1.6 (through the cube, out of both sides)
  bunny       the closed bunny and a copy translated by 15% of its bounding
              box's diagonal-ish extent (0.15, 0.1, 0.05 of the box sides)
              and rotated 10 degrees about (0.3, 1, 0.2) around its centre

Every position is rounded to float32 once, here, and written as float32:
every tool (cg-csg, CGAL, manifold, whose Mesh holds float32) then reads
exactly the same numbers.  Prints one line per file: name, vertices,
triangles.  Needs numpy.
"""
import argparse
import math
import os
import sys

import numpy as np


def write_ply(path, v, f):
    v = np.ascontiguousarray(v, dtype='<f4')
    f = np.asarray(f, dtype='<i4')
    rec = np.empty(len(f), dtype=[('n', 'u1'), ('i', '<i4', (3,))])
    rec['n'] = 3
    rec['i'] = f
    with open(path, 'wb') as fp:
        fp.write((
            'ply\nformat binary_little_endian 1.0\ncomment cg csg benchmark input\n'
            'element vertex %d\nproperty float x\nproperty float y\nproperty float z\n'
            'element face %d\nproperty list uchar int vertex_indices\nend_header\n'
            % (len(v), len(f))).encode())
        fp.write(v.tobytes())
        fp.write(rec.tobytes())
    print('%s %d %d' % (os.path.basename(path), len(v), len(f)))


def uv_sphere(nu, nv):
    """UV sphere of radius 1: nu longitudes, nv latitude bands, 2 nu (nv - 1) triangles, outward."""
    verts = [(0.0, 0.0, 1.0)]
    for j in range(1, nv):
        th = math.pi * j / nv
        for i in range(nu):
            ph = 2 * math.pi * i / nu
            verts.append((math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)))
    verts.append((0.0, 0.0, -1.0))
    south = len(verts) - 1
    ring = lambda j, i: 1 + (j - 1) * nu + (i % nu)
    faces = []
    for i in range(nu):
        faces.append((0, ring(1, i), ring(1, i + 1)))
    for j in range(1, nv - 1):
        for i in range(nu):
            a, b, c, d = ring(j, i), ring(j, i + 1), ring(j + 1, i + 1), ring(j + 1, i)
            faces.append((a, d, c))
            faces.append((a, c, b))
    for i in range(nu):
        faces.append((south, ring(nv - 1, i + 1), ring(nv - 1, i)))
    return np.array(verts), np.array(faces)


def rotation(axis, deg):
    a = np.asarray(axis, dtype=float)
    a /= np.linalg.norm(a)
    t = math.radians(deg)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * (k @ k)


def cube():
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    # index = 4 x + 2 y + z (0/1); two outward triangles per side
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = []
    for a, b, c, d in quads:
        f += [(a, b, c), (a, c, d)]
    return v, np.array(f)


def cylinder(n, r, z0, z1):
    v = [(0.0, 0.0, z0), (0.0, 0.0, z1)]
    for k in range(n):
        ph = 2 * math.pi * k / n
        v.append((r * math.cos(ph), r * math.sin(ph), z0))
        v.append((r * math.cos(ph), r * math.sin(ph), z1))
    f = []
    for k in range(n):
        b0, t0 = 2 + 2 * k, 3 + 2 * k
        b1, t1 = 2 + 2 * ((k + 1) % n), 3 + 2 * ((k + 1) % n)
        f += [(0, b1, b0), (1, t0, t1), (b0, b1, t1), (b0, t1, t0)]
    return np.array(v), np.array(f)


def read_off(path):
    with open(path) as fp:
        tok = fp.read().split()
    if tok[0] != 'OFF':
        sys.exit('csg_inputs.py: %s: not an OFF file' % path)
    nv, nf = int(tok[1]), int(tok[2])
    v = np.array(tok[4:4 + 3 * nv], dtype=float).reshape(nv, 3)
    rest = np.array(tok[4 + 3 * nv:], dtype=np.int64)
    if len(rest) >= 4 * nf and np.all(rest[0:4 * nf:4] == 3):
        f = rest[:4 * nf].reshape(nf, 4)[:, 1:]
    else:
        sys.exit('csg_inputs.py: %s: only triangle OFF files' % path)
    return v, f


def f32(v):
    return np.asarray(v, dtype=np.float32).astype(float)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('dir')
    ap.add_argument('--bunny', default=None)
    ap.add_argument('--cases', default='sphere20k sphere500k cubecyl bunny')
    a = ap.parse_args()
    os.makedirs(a.dir, exist_ok=True)
    out = lambda n: os.path.join(a.dir, n)
    for case in a.cases.split():
        if case in ('sphere20k', 'sphere500k'):
            nu, nv = (142, 71) if case == 'sphere20k' else (708, 354)
            v, f = uv_sphere(nu, nv)
            write_ply(out(case + '_a.ply'), f32(v), f)
            vb = v @ rotation((1, 2, 3), 7).T + np.array([0.6, 0.05, 0.03])
            write_ply(out(case + '_b.ply'), f32(vb), f)
        elif case == 'cubecyl':
            v, f = cube()
            write_ply(out('cubecyl_a.ply'), f32(v), f)
            v, f = cylinder(256, 0.45, -1.6, 1.6)
            v = v @ rotation((1, 0.5, 0), 3).T + np.array([0.05, -0.03, 0.0])
            write_ply(out('cubecyl_b.ply'), f32(v), f)
        elif case == 'bunny':
            if not a.bunny or not os.path.exists(a.bunny):
                sys.exit('csg_inputs.py: bunny: no closed bunny (--bunny PATH)')
            v, f = read_off(a.bunny)
            write_ply(out('bunny_a.ply'), f32(v), f)
            lo, hi = v.min(0), v.max(0)
            c = (lo + hi) / 2
            vb = (v - c) @ rotation((0.3, 1, 0.2), 10).T + c + (hi - lo) * np.array([0.15, 0.1, 0.05])
            write_ply(out('bunny_b.ply'), f32(vb), f)
        else:
            sys.exit('csg_inputs.py: unknown case %s' % case)


if __name__ == '__main__':
    main()
