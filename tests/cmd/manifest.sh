# cg-check --json against the independently measured corpus manifest
# (../shared/checks/report-vs-manifest: boundary edges, non-manifold edges
# and components on every OBJ/PLY/STL/OFF file), plus more fields here.
. "$(dirname "$0")/common.bash"
need_data MANIFEST.metrics.json
need_bin cg-check cg-info
CHECKS=$DATA/../checks
[ -f "$CHECKS/report-vs-manifest" ] || _missing data "$CHECKS/report-vs-manifest absent"
# Every file must agree, those with NaN/Inf coordinates too: cg-check reads
# them and reports the non-finite vertices as a defect (exit 1, not 3).
python3 "$CHECKS/report-vs-manifest" "$BIN" > "$T/rvm.txt" 2>&1
others=$(grep -v ' corpus meshes agree' "$T/rvm.txt" || true)
check "report-vs-manifest: $others" test -z "$others"
check "checker ran" grep -q ' corpus meshes agree' "$T/rvm.txt"
nonfinite=$(python3 -c "
import json,sys
for e in json.load(open(sys.argv[1])):
    n = (e.get('metrics') or {}).get('nan_or_inf_coords')
    if n: print(e['file'])" "$DATA/MANIFEST.metrics.json")
for f in $nonfinite; do
  expect_exit 1 "$BIN/cg-check" --json "$DATA/$f"
  n=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['nonfinite_vertices'])" "$T/out")
  # the manifest counts coordinates, cg counts vertices: at least one, at most that many
  want=$(python3 -c "
import json,sys
for e in json.load(open(sys.argv[1])):
    if e['file'] == sys.argv[2]: print(e['metrics']['nan_or_inf_coords'])" "$DATA/MANIFEST.metrics.json" "$f")
  check "$f: $n non-finite vertices reported (manifest: $want coordinates)" [ "$n" -ge 1 ] && [ "$n" -le "$want" ]
done
tail -1 "$T/rvm.txt"
# the other fields of MANIFEST.metrics.json
python3 - "$BIN" "$DATA" <<'PY' > "$T/more.txt" 2>&1 && ok || bad "manifest fields: $(cat "$T/more.txt" | tail -30)"
import json, os, subprocess, sys
bindir, data = sys.argv[1], sys.argv[2]
pairs = [("vertices", "vertices"), ("faces", "faces"), ("edges", "edges"),
         ("boundary_loops", "boundary_loops"), ("nonmanifold_vertices", "nonmanifold_vertices"),
         ("orientation_conflicts", "orientation_conflict_edges"),
         ("duplicate_faces", "duplicate_faces"), ("duplicate_vertices", "duplicate_position_vertices"),
         ("unreferenced_vertices", "unreferenced_vertices"), ("euler", "euler_characteristic")]
bad = total = 0
for e in json.load(open(os.path.join(data, "MANIFEST.metrics.json"))):
    f, m = e["file"], e.get("metrics") or {}
    if not f.lower().endswith((".obj", ".ply", ".stl", ".off")) or "faces" not in m:
        continue
    total += 1
    p = subprocess.run([os.path.join(bindir, "cg-info"), "--json", os.path.join(data, f)],
                       capture_output=True, text=True)
    try:
        j = json.loads(p.stdout)
    except ValueError:
        print(f, "no json", p.stderr.strip()); bad += 1; continue
    if f.lower().endswith(".stl"):
        # STL has no vertex list: raw vertex counts do not carry over
        pairs_f = [p_ for p_ in pairs if p_[0] not in ("vertices", "duplicate_vertices", "unreferenced_vertices")]
    elif f.lower().endswith(".obj") and ("vt" in e.get("format", "") or "vn" in e.get("format", "")):
        pairs_f = [p_ for p_ in pairs if p_[0] not in ("vertices", "duplicate_vertices", "unreferenced_vertices")]
    else:
        pairs_f = pairs
    diffs = [f"{a}={j.get(a)} want {m.get(b)}" for a, b in pairs_f if b in m and j.get(a) != m.get(b)]
    if m.get("signed_volume") is not None and m["signed_volume"] != m["signed_volume"]:  # NaN: ours must be too
        if j.get("volume") is not None: diffs.append(f"volume={j['volume']} want NaN (null)")
    elif m.get("signed_volume") is not None and abs(j["volume"] - m["signed_volume"]) > 1e-4 * max(1e-9, abs(m["signed_volume"])) + 1e-9:
        diffs.append(f"volume={j['volume']} want {m['signed_volume']}")
    if diffs:
        bad += 1; print(f + ": " + ", ".join(diffs))
print(f"{total - bad}/{total} agree on all fields")
sys.exit(1 if bad else 0)
PY
tail -1 "$T/more.txt"
finish
