"""draco_err.py ORIG.ply DECODED.ply QP [PROPS]: the quantisation error of a
Draco round trip, for tests/cmd/draco_write.sh.

Both files are ascii PLY as cg-convert -f ply-ascii writes them.  Draco
reorders and merges points, so each original vertex is matched with its
nearest decoded point in the max norm (and each decoded point with its
nearest original; vertices no face uses are left out): with QP bits, both distances must stay within half a grid
step, step = (longest side of the original bounding box) / (2^QP - 1), plus
float rounding.  QP 0 (not quantised) wants them exact.  PROPS (default
"x,y,z") names the properties compared (e.g. "s,t" for uvs, then the box is
theirs).  Prints "max_err step ratio" and exits 1 when the bound is broken.
numpy only (a hashed grid, no scipy)."""
import sys

import numpy as np


def read_ply(path, props):
    with open(path, "rb") as f:
        names, nv = [], None
        in_vertex = False
        while True:
            line = f.readline().decode().strip()
            if line.startswith("element"):
                in_vertex = line.split()[1] == "vertex"
                if in_vertex:
                    nv = int(line.split()[2])
            elif line.startswith("property") and in_vertex:
                names.append(line.split()[-1])
            elif line == "end_header":
                break
        rows = np.loadtxt(f, max_rows=nv, ndmin=2)
        used = np.zeros(nv, dtype=bool)
        for line in f:  # faces: "n i0 i1 ...": Draco drops the vertices none uses
            used[[int(x) for x in line.split()[1:]]] = True
    cols = [names.index(p) for p in props]
    return rows[:, cols], used


def nearest_linf(a, b, cell):
    """For each row of a, the max-norm distance to its nearest row of b
    (looked for in the 3^k cells around it: exact when it is within cell)."""
    k = a.shape[1]
    key = np.floor(b / cell).astype(np.int64)
    grid = {}
    for i, c in enumerate(map(tuple, key)):
        grid.setdefault(c, []).append(i)
    offs = np.array(np.meshgrid(*[[-1, 0, 1]] * k)).T.reshape(-1, k)
    out = np.full(len(a), np.inf)
    ka = np.floor(a / cell).astype(np.int64)
    for i in range(len(a)):
        idx = []
        for o in offs:
            idx.extend(grid.get(tuple(ka[i] + o), ()))
        if idx:
            out[i] = np.abs(b[idx] - a[i]).max(axis=1).min()
    return out


def main():
    orig_path, dec_path, qp = sys.argv[1], sys.argv[2], int(sys.argv[3])
    props = (sys.argv[4] if len(sys.argv) > 4 else "x,y,z").split(",")
    (a, used), (b, _) = read_ply(orig_path, props), read_ply(dec_path, props)
    extent = float((a.max(axis=0) - a.min(axis=0)).max())  # over all vertices: the widest grid Draco may take
    a = a[used]
    step = extent / (2**qp - 1) if qp > 0 else 0.0
    slack = 4 * np.finfo(np.float32).eps * float(np.abs(a).max())  # float rounding of the dequantised value
    bound = step / 2 + slack
    cell = max(step, extent * 1e-6, 1e-30)
    e1, e2 = nearest_linf(a, b, cell), nearest_linf(b, a, cell)
    err = float(max(e1.max(), e2.max()))
    print("%.9g %.9g %.4f" % (err, step, err / step if step else 0.0))
    sys.exit(0 if err <= bound else 1)


if __name__ == "__main__":
    main()
