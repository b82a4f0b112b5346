#!/usr/bin/python3
"""VTK Flying Edges peer of the volume benchmark (issue 14; tests/bench/volume.sh).

    vtk_flying_edges.py RAW N [--iso V] [--threads T] [--marching-cubes] [--normals]
                        [--spacing H] [-o OUT.vtp]

RAW is N^3 float32 little-endian, x fastest: value (i,j,k) at float offset
i + N*(j + N*k), which is vtkImageData's point order (what `vdb_peer raw N`
writes; spacing 1/N, origin 0).  Times vtkFlyingEdges3D (and with
--marching-cubes also vtkMarchingCubes) on it with the SMP backend limited to
T threads (default 2), and prints one JSON line per filter:
  {"tool":"vtk","op":"flying_edges","voxels":N^3,"seconds":..,"voxels_per_second":..,"triangles":..}
Normals and gradients are off by default (vdb_peer tomesh and cg-contour make
none).  The time is the filter's Update() alone: reading the file and
wrapping it as vtkImageData are not timed.

Needs the Debian package python3-vtk9 (the system /usr/bin/python3; a pyenv
python does not see it).  Exit 3 on an unreadable or wrongly sized RAW.
"""
import argparse
import json
import os
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("raw")
    ap.add_argument("n", type=int)
    ap.add_argument("--iso", type=float, default=0.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--spacing", type=float, default=None, help="voxel size (default 1/N)")
    ap.add_argument("--marching-cubes", action="store_true", help="also time vtkMarchingCubes")
    ap.add_argument("--normals", action="store_true", help="compute normals (off by default)")
    ap.add_argument("-o", dest="out", default=None, help="write the flying-edges surface (.vtp)")
    a = ap.parse_args()
    try:
        import numpy as np
        import vtk
        from vtk.util import numpy_support
    except ImportError as e:
        print("vtk_flying_edges: %s (apt-get install python3-vtk9; run with /usr/bin/python3)" % e, file=sys.stderr)
        return 3
    n = a.n
    if n < 2:
        print("vtk_flying_edges: N must be >= 2", file=sys.stderr)
        return 2
    try:
        size = os.path.getsize(a.raw)
    except OSError as e:
        print("vtk_flying_edges: cannot read %s: %s" % (a.raw, e.strerror), file=sys.stderr)
        return 3
    if size != 4 * n ** 3:
        print("vtk_flying_edges: %s has %d bytes, expected 4*N^3 = %d" % (a.raw, size, 4 * n ** 3), file=sys.stderr)
        return 3

    vtk.vtkSMPTools.Initialize(a.threads)
    threads = vtk.vtkSMPTools.GetEstimatedNumberOfThreads()
    backend = vtk.vtkSMPTools.GetBackend()

    arr = np.fromfile(a.raw, dtype="<f4")
    h = a.spacing if a.spacing else 1.0 / n
    img = vtk.vtkImageData()
    img.SetDimensions(n, n, n)
    img.SetSpacing(h, h, h)
    img.SetOrigin(0.0, 0.0, 0.0)
    scal = numpy_support.numpy_to_vtk(arr, deep=0, array_type=vtk.VTK_FLOAT)
    scal.SetName("field")
    img.GetPointData().SetScalars(scal)

    filters = [("flying_edges", vtk.vtkFlyingEdges3D())]
    if a.marching_cubes:
        filters.append(("marching_cubes", vtk.vtkMarchingCubes()))
    for op, f in filters:
        f.SetInputData(img)
        f.SetValue(0, a.iso)
        f.SetComputeNormals(a.normals)
        f.SetComputeGradients(False)
        f.SetComputeScalars(False)
        t0 = time.perf_counter()
        c0 = time.process_time()
        f.Update()
        secs = time.perf_counter() - t0
        cpu = time.process_time() - c0
        out = f.GetOutput()
        tris = out.GetNumberOfCells()
        print(json.dumps({
            "tool": "vtk", "op": op, "n": n, "voxels": n ** 3, "iso": a.iso,
            "threads": threads, "smp_backend": backend,
            "seconds": round(secs, 6), "cpu_seconds": round(cpu, 6),
            "voxels_per_second": round(n ** 3 / secs, 1) if secs > 0 else 0.0,
            "triangles": tris, "points": out.GetNumberOfPoints(),
            "triangles_per_second": round(tris / secs, 1) if secs > 0 else 0.0,
        }), flush=True)
        if a.out and op == "flying_edges":
            w = vtk.vtkXMLPolyDataWriter()
            w.SetFileName(a.out)
            w.SetInputData(out)
            w.SetDataModeToBinary()
            w.Write()
        f.SetInputData(None)
        del out
    return 0


if __name__ == "__main__":
    sys.exit(main())
