#!/usr/bin/env python3
"""Repair benchmark: run cg-repair, admesh and the CGAL pipeline driver on
every broken corpus asset and judge every output the same way.

Usage: repair_judge.py BUILD_DIR [--data DIR] [--keep DIR] [--json FILE]
                       [--timeout S] [--only SUBSTRING]
                       [--check-bin PATH] [--cgal-bin PATH] [--repair-bin PATH]
                       [--tools LIST]
The --*-bin options take cg-check, the CGAL driver or cg-repair from
elsewhere (e.g. a build with the bridges) instead of BUILD_DIR.
--tools takes a comma-separated subset of cg-repair,admesh,cgal (e.g.
--tools cg-repair,admesh skips the slow CGAL column).

Success for an output (all must hold):
  closed    no boundary edge, no non-manifold edge        (cg-check --json)
  manifold  no non-manifold edge or vertex                 (cg-check --json)
  oriented  no orientation conflict                        (cg-check --json)
  outward   signed volume > 0                              (cg-check --json)
  no selfint  no intersecting face pair   (cg-check --json --self-intersections, when available)
  area      area of the result >= 90% of the area of the input's distinct
            surface: faces on the same corner positions (duplicates in either
            orientation) count once, walls between two solids sharing a face
            not at all (see distinct_area)              (cg-convert -f off)
  shape     >= 99% of the input's vertices within 1% of the input's
            bounding-box diagonal from the result          (cg-distance --json)
A second count, "solid-aware shape", replaces the shape rule by: >= 99% of
the input's vertices within 1% of the result or inside it (a correct union
of interpenetrating shells drops the parts inside the solid, such as a
handle's end inside a pot), and >= 90% of the result's area within 1% of
the input (a true union's surface lies almost entirely on the input's; a
hull that swallows the input, or a result with invented sheets, does not
pass); and the area
rule by a coverage: >= 90% of the input's area that does not lie inside the
result (area samples farther than 1% from it and inside it are left out)
lies within 1% of it, again only for a result with >= 90% of its area on
the input (ON_INPUT_MIN).  (Comparing area totals would count coincident sheets twice,
such as a liquid filling a mug or two CSG operands sharing a face: the
result has them once.)  Every other rule is the same.  In the table "s:" marks a failure that passes it.
Failure codes in the table: noout (no output / unreadable), exit=N (tool
failed and wrote nothing), timeout, open, nm, orient, inward, si, area,
shape, noconv (admesh: cg-convert could not make an STL of the
input).  Time is the wall-clock time of the tool alone (admesh: without the
conversion of the input to STL).  Assets are run one after another so the
timings are comparable; nothing here asserts a time.
"""
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

# solid-aware rules: the share of the result's area that must lie within 1%
# of the input (a true union's surface lies almost entirely on the input's)
ON_INPUT_MIN = 0.9
EXTS = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")
SUBDIRS = ("broken", "more/broken")


def run(cmd, timeout):
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout)
        return p.returncode, p.stdout, p.stderr, time.monotonic() - t0
    except subprocess.TimeoutExpired:
        return None, b"", b"timeout", time.monotonic() - t0


def load_json(out):
    try:
        return json.loads(out.decode("utf-8", "replace"))
    except ValueError:
        return None


def fnum(x):
    return x if isinstance(x, (int, float)) and math.isfinite(x) else None


class Judge:
    def __init__(self, build, timeout, check_bin):
        self.build = build
        self.check_bin = check_bin
        self.timeout = timeout
        self.si = None  # does cg-check know --self-intersections (with the bridge)?

    def probe_selfint(self, sample):
        rc, out, err, _ = run([self.check_bin, "--json", "--self-intersections", sample], 60)
        j = load_json(out)
        self.si = j is not None and "self_intersections" in j
        if not self.si:
            msg = err.decode("utf-8", "replace").strip().splitlines()
            self.si_note = msg[0] if msg else "no self_intersections key"
        return self.si

    def info(self, path):
        rc, out, err, _ = run([os.path.join(self.build, "cg-info"), "--json", path], self.timeout)
        return load_json(out) if rc == 0 else None

    def check(self, path):
        cmd = [self.check_bin, "--json"]
        if self.si:
            cmd.append("--self-intersections")
        rc, out, err, _ = run(cmd + [path], self.timeout)
        return load_json(out) if rc in (0, 1) else None

    def distinct_area(self, path, tmpdir):
        """Area of the input's distinct surface, the surface a valid result
        can have: faces on the same set of corner positions (duplicates, in
        either orientation) count once, as a duplicated face is one piece of
        surface and removing duplicates is part of every repair; and an
        opposite-oriented duplicate pair with an edge that, duplicates
        counted once, still has more than two faces is a wall between two
        solids sharing that face (two tetrahedra glued on a face, the floors
        of stacked storeys) and counts zero: a closed 2-manifold without
        self-intersections cannot keep it next to the solids' sides.
        Polygons are fan-triangulated (as cg-info does); faces with
        non-finite corners are left out.  None when the input cannot be
        converted."""
        off = os.path.join(tmpdir, "distinct_area.off")
        rc, _, _, _ = run([os.path.join(self.build, "cg-convert"), path, "-o", off, "-f", "off",
                           "--no-normals", "--no-uvs", "--no-colors"], self.timeout)
        if rc != 0:
            return None
        try:
            with open(off) as f:
                tok = [l.split("#")[0].split() for l in f]
        except (OSError, UnicodeDecodeError):
            return None
        finally:
            if os.path.exists(off):
                os.remove(off)
        tok = [t for t in tok if t]
        if not tok or tok[0][0].upper() != "OFF":
            return None
        head = tok[0][1:] if len(tok[0]) > 1 else tok[1]
        start = 1 if len(tok[0]) > 1 else 2
        nv, nf = int(head[0]), int(head[1])
        pos = [tuple(float(x) for x in t[:3]) for t in tok[start:start + nv]]

        def cyc(c):  # the corner cycle rotated to start at its smallest position
            i = c.index(min(c))
            return tuple(c[i:] + c[:i])

        faces = {}  # sorted corners -> (corners, set of oriented cycles)
        for t in tok[start + nv:start + nv + nf]:
            k = int(t[0])
            c = [pos[int(i)] for i in t[1:1 + k]]
            if k < 3 or not all(math.isfinite(x) for p3 in c for x in p3):
                continue
            key = tuple(sorted(c))
            if key not in faces:
                faces[key] = (c, set())
            faces[key][1].add(cyc(c))
        edges = {}
        for c, _ in faces.values():
            for i in range(len(c)):
                e = tuple(sorted((c[i], c[(i + 1) % len(c)])))
                edges[e] = edges.get(e, 0) + 1
        total = 0.0
        for c, cycles in faces.values():
            if cyc(c[::-1]) in cycles and cyc(c) in cycles and \
                    any(edges[tuple(sorted((c[i], c[(i + 1) % len(c)])))] > 2 for i in range(len(c))):
                continue  # a wall between two solids
            a = c[0]
            for i in range(1, len(c) - 1):
                b, d = c[i], c[i + 1]
                u = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
                v = (d[0] - a[0], d[1] - a[1], d[2] - a[2])
                n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
                total += 0.5 * math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
        return total

    def distance(self, a, b):
        rc, out, err, _ = run([os.path.join(self.build, "cg-distance"), "--json", "--inside", "--samples", "20000", a, b],
                              self.timeout)
        return load_json(out) if rc == 0 else None

    def judge(self, inp, inp_area, out):
        """Returns (ok, [failure codes], details)."""
        if not out or not os.path.exists(out) or os.path.getsize(out) == 0:
            return False, ["noout"], {}
        r = self.check(out)
        if r is None:
            return False, ["noout"], {}
        fails = []
        if not r.get("closed"):
            fails.append("open")
        if not r.get("manifold") or r.get("nonmanifold_edges", 0):
            fails.append("nm")
        if r.get("orientation_conflicts", 0) or (not r.get("oriented") and "nm" not in fails):
            fails.append("orient")
        vol = fnum(r.get("volume"))
        if vol is None or vol <= 0:
            fails.append("inward")
        if self.si and r.get("self_intersections", 0):
            fails.append("si")
        area = fnum(r.get("area"))
        if inp_area and (area is None or area < 0.9 * inp_area):
            fails.append("area")
        d = self.distance(inp, out)
        frac = d.get("fraction_a_within") if d else None
        kept = d.get("fraction_a_kept") if d else None
        on_input = d.get("area_fraction_b_within") if d else None
        if frac is None or frac < 0.99:
            fails.append("shape")
        # the solid-aware variant (see the module comment): input vertices
        # inside the result count as kept
        # inside the result count as kept, and the input's surface that is
        # not inside it must lie on it (a coverage, so that coincident
        # sheets, such as a liquid filling a mug, are not counted twice);
        # both only for a result that lies mostly on the input
        hidden = d.get("area_fraction_a_inside") if d else None
        covered = d.get("area_fraction_a_within") if d else None
        on_surface = on_input is not None and on_input >= ON_INPUT_MIN
        solid_area = "area" not in fails or (on_surface and hidden is not None and covered is not None and
                                             hidden < 1 and covered >= 0.9 * (1 - hidden))
        solid_shape = "shape" not in fails or (on_surface and kept is not None and kept >= 0.99)
        solid_ok = not [f for f in fails if f not in ("shape", "area")] and solid_area and solid_shape
        det = {"area_ratio": (area / inp_area) if (area is not None and inp_area) else None,
               "within": frac, "kept": kept, "area_on_input": on_input, "solid_ok": solid_ok,
               "hausdorff_rel": d.get("hausdorff_rel") if d else None,
               "self_intersections": r.get("self_intersections")}
        return not fails, fails, det


def main(argv):
    args = {"--data": None, "--keep": None, "--json": None, "--timeout": "120", "--only": None,
            "--check-bin": None, "--cgal-bin": None, "--repair-bin": None, "--tools": None}
    pos = []
    i = 1
    while i < len(argv):
        if argv[i] in args and i + 1 < len(argv):
            args[argv[i]] = argv[i + 1]
            i += 2
        else:
            pos.append(argv[i])
            i += 1
    build = os.path.abspath(pos[0] if pos else os.environ.get("CG_BIN", "build"))
    here = os.path.dirname(os.path.abspath(__file__))
    data = os.path.normpath(args["--data"] or os.environ.get("CG_DATA")
                            or os.path.join(here, "..", "..", "..", "shared", "data"))
    timeout = float(args["--timeout"])
    for tool in ("cg-check", "cg-info", "cg-distance", "cg-convert"):
        if not os.access(os.path.join(build, tool), os.X_OK):
            sys.exit("bench_repair: %s/%s is missing: build it first" % (build, tool))

    assets = []
    for sub in SUBDIRS:
        d = os.path.join(data, sub)
        if not os.path.isdir(d):
            continue
        for name in sorted(os.listdir(d)):
            if name.lower().endswith(EXTS) and (not args["--only"] or args["--only"] in name):
                assets.append((sub, name, os.path.join(d, name)))
    if not assets:
        sys.exit("bench_repair: no assets under %s" % data)

    ours = os.path.abspath(args["--repair-bin"] or os.path.join(build, "cg-repair"))
    cgal = os.path.abspath(args["--cgal-bin"] or os.path.join(build, "tests", "bench", "cgal_repair"))
    check_bin = os.path.abspath(args["--check-bin"] or os.path.join(build, "cg-check"))
    admesh = shutil.which("admesh")
    tools = []
    if os.access(ours, os.X_OK):
        tools.append("cg-repair")
    if admesh:
        tools.append("admesh")
    if os.access(cgal, os.X_OK):
        tools.append("cgal")
    if args["--tools"]:
        want = set(args["--tools"].split(","))
        tools = [t for t in tools if t in want]
    missing = [t for t, ok in (("cg-repair", os.access(ours, os.X_OK)), ("admesh", bool(admesh)),
                               ("cgal (tests/bench/cgal_repair)", os.access(cgal, os.X_OK))) if not ok]

    J = Judge(build, timeout, check_bin)
    J.probe_selfint(assets[0][2])
    work = args["--keep"] or tempfile.mkdtemp(prefix="cg-bench-repair-")
    os.makedirs(work, exist_ok=True)
    print("repair benchmark: %d assets from %s; build %s" % (len(assets), data, build))
    print("cg-repair: %s; cgal: %s; judge: %s" % (ours, cgal, check_bin))
    print("tools: %s%s" % (", ".join(tools), ("; missing: " + ", ".join(missing)) if missing else ""))
    if not J.si:
        print("NOTE: self-intersections NOT judged (%s)" % J.si_note)
    print()

    rows = []
    colw = 30
    hdr = "%-40s %-6s" % ("asset", "input") + "".join(" %-*s" % (colw, t) for t in tools)
    print(hdr)
    print("-" * len(hdr))
    for sub, name, path in assets:
        base = os.path.splitext(name)[0]
        stem = os.path.join(work, sub.replace("/", "_") + "_" + base)
        info = J.info(path)
        inp_area = fnum(info.get("area")) if info else None
        if inp_area is None:  # NaN coordinates: fall back to the finite triangles' area
            d = J.distance(path, path)
            inp_area = fnum(d.get("area_a")) if d else None
        distinct = fnum(J.distinct_area(path, work))
        if distinct:  # duplicate faces count once (see distinct_area)
            inp_area = distinct
        in_ok, in_fails, _ = J.judge(path, inp_area, path)
        row = {"asset": sub + "/" + name, "input_ok": in_ok, "input_fails": in_fails, "tools": {}}
        for t in tools:
            out = stem + "." + t + (".stl" if t == "admesh" else ".ply")
            if os.path.exists(out):
                os.remove(out)
            if t == "cg-repair":
                rc, so, se, dt = run([ours, path, "-o", out, "--quiet"], timeout)
            elif t == "cgal":
                rc, so, se, dt = run([cgal, path, out], timeout)
            else:
                stl = stem + ".in.stl"
                crc, _, cse, _ = run([os.path.join(build, "cg-convert"), path, "-o", stl, "-f", "stl"], timeout)
                if crc != 0:  # cg-convert could not read it: admesh never sees it
                    rc, dt = "conv", 0.0
                else:
                    rc, so, se, dt = run([admesh, "--exact", "--nearby", "--remove-unconnected", "--fill-holes",
                                          "--normal-directions", "--normal-values", "-b", out, stl], timeout)
            if rc is None:
                ok, fails, det = False, ["timeout"], {}
            else:
                ok, fails, det = J.judge(path, inp_area, out)
                if fails == ["noout"] and rc == "conv":
                    fails = ["noconv"]
                elif fails == ["noout"] and rc != 0:
                    fails = ["exit=%d" % rc]
            row["tools"][t] = {"ok": ok, "fails": fails, "time": dt, "exit": rc, **det}
        rows.append(row)
        cells = []
        for t in tools:
            r = row["tools"][t]
            s = ("y" if r["ok"] else ("s" if r.get("solid_ok") else "n") + ":" + ",".join(r["fails"]))
            cells.append(" %-*s" % (colw, "%-21s %6.2fs" % (s[:21], r["time"])))
        print("%-40s %-6s" % (row["asset"][:40], "y" if in_ok else "n") + "".join(cells), flush=True)

    print()
    n = len(rows)
    summary = {}
    print("%-12s %10s %8s %14s" % ("tool", "success", "rate", "median time"))
    for t in tools:
        succ = sum(1 for r in rows if r["tools"][t]["ok"])
        med = statistics.median(r["tools"][t]["time"] for r in rows)
        worse = sum(1 for r in rows if r["input_ok"] and not r["tools"][t]["ok"])
        solid = sum(1 for r in rows if r["tools"][t].get("solid_ok"))
        summary[t] = {"success": succ, "rate": succ / n, "median_time": med, "made_worse": worse,
                      "success_solid_aware": solid}
        print("%-12s %6d/%-3d %7.0f%% %12.3fs   (valid inputs broken: %d; solid-aware shape: %d/%d = %.0f%%)"
              % (t, succ, n, 100.0 * succ / n, med, worse, solid, n, 100.0 * solid / n))
    peers = [t for t in tools if t != "cg-repair"]
    if peers:
        best = sum(1 for r in rows if any(r["tools"][t]["ok"] for t in peers))
        print("%-12s %6d/%-3d %7.0f%%" % ("best peer", best, n, 100.0 * best / n))
    if "cg-repair" in tools:
        o = summary["cg-repair"]
        for t in peers:
            p = summary[t]
            sr = (o["rate"] / p["rate"]) if p["rate"] else float("inf")
            tr = (o["median_time"] / p["median_time"]) if p["median_time"] else float("inf")
            print("ours/%s: success %.2fx, median time %.2fx" % (t, sr, tr))
    print("input already valid: %d/%d" % (sum(1 for r in rows if r["input_ok"]), n))
    print("success = closed, manifold, oriented, outward%s, area >= 90%%, 99%% of input vertices within 1%% of diagonal"
          % (", no self-intersections" if J.si else " (self-intersections NOT judged)"))
    if args["--json"]:
        with open(args["--json"], "w") as f:
            json.dump({"assets": rows, "summary": summary, "self_intersections_judged": J.si}, f, indent=1)
    if not args["--keep"]:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
