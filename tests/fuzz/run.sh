#!/usr/bin/env bash
# tests/fuzz/run.sh [SECONDS] - build the libFuzzer harnesses in their own
# clang build directory and run each for SECONDS (default 20).  CI runs
# 15 s each (scripts/test.sh, CG_FUZZ_SECONDS); longer runs on demand, e.g.
#   CG_FUZZ_TARGETS="gltf pipeline" bash tests/fuzz/run.sh 600
#
# Harnesses: one per reader (ply obj stl off glb), gltf (JSON text), cgv
# (the volume stream; seeds from tests/fuzz/cgv_seeds.py), scalar (NRRD and
# MetaImage; seeds from tests/fuzz/scalar_seeds.py), tet (the .vtu, .msh and
# TetGen readers, a selector byte first; seeds: a cube in each), drc
# (Draco, through the bridge's decoder compiled into the harness), probe (no
# format forced) and pipeline (any format, then report, repair, simplify).
# Seeds: small files (<= 64 KiB) of the matching format from the shared
# corpus (../shared/data, or $CG_DATA) and the repository's data/ -- for
# gltf, .gltf files with their external buffers embedded as data: URIs; for
# probe and pipeline, every format; nothing is copied into the repository.  Exits non-zero when a harness crashes, leaks
# or times out, and prints the reproducer path; reproduce with
#   build-fuzz/tests/fuzz/fuzz_<fmt> <reproducer>
#
# Environment: CG_FUZZ_RUNS (N runs from CG_FUZZ_SEED, default 1, instead of
# SECONDS: repeatable; scripts/test.sh sets 40000), CG_FUZZ_BUILD (build dir, default <repo>/build-fuzz),
# CG_FUZZ_CC (default clang-14, else clang), CG_FUZZ_TARGETS (default
# "ply obj stl off glb gltf cgv scalar tet xyz nurbs drc probe pipeline"), CG_DATA (corpus root).
# A harness this configuration cannot build (drc without libdraco-dev or
# clang++) is skipped with a note, or fails under CG_REQUIRE_BRIDGES=1.
set -u
secs=${1:-20}
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${CG_FUZZ_BUILD:-$root/build-fuzz}
data=${CG_DATA:-$root/../shared/data}
targets=${CG_FUZZ_TARGETS:-"ply obj stl off glb gltf cgv scalar tet xyz nurbs drc probe pipeline"}
cc=${CG_FUZZ_CC:-}
if [ -z "$cc" ]; then
  if command -v clang-14 >/dev/null 2>&1; then cc=clang-14
  elif command -v clang >/dev/null 2>&1; then cc=clang
  else echo "fuzz: no clang found (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 2; fi
fi

cxx=${CG_FUZZ_CXX:-$(echo "$cc" | sed 's/clang/clang++/')}
command -v "$cxx" >/dev/null 2>&1 || cxx=
echo "fuzz: configuring $build with $cc${cxx:+ and $cxx}"
cmake -S "$root" -B "$build" -DCMAKE_C_COMPILER="$cc" ${cxx:+-DCMAKE_CXX_COMPILER="$cxx"} -DCMAKE_BUILD_TYPE=Release \
      -DCG_FUZZ=ON -DCG_BRIDGES=OFF -DCG_BENCH=OFF -DBUILD_TESTING=ON >"$build.configure.log" 2>&1 \
  || { cat "$build.configure.log" >&2; echo "fuzz: configure failed" >&2; exit 2; }
status=0
built=$(cat "$build/tests/fuzz/fuzzers.txt" 2>/dev/null)
fuzzers="" run_targets=""
for t in $targets; do
  case ";$built;" in
    *";fuzz_$t;"*) fuzzers="$fuzzers fuzz_$t" run_targets="$run_targets $t";;
    *) echo "fuzz: fuzz_$t is not built in this configuration (see $build.configure.log): skipped" >&2
       case "${CG_REQUIRE_BRIDGES:-0}" in 0|'') ;; *) echo "fuzz: CG_REQUIRE_BRIDGES=1: fuzz_$t is required" >&2; status=1;; esac;;
  esac
done
[ -n "$fuzzers" ] || { echo "fuzz: nothing to build" >&2; exit 2; }
# shellcheck disable=SC2086
cmake --build "$build" -j2 --target $fuzzers || { echo "fuzz: build failed" >&2; exit 2; }

work=$build/fuzz-work
rm -rf "$work/seeds"
# .gltf seeds: external buffers embedded as data: URIs (the harness has no directory)
gltf_seeds() { # gltf_seeds OUTDIR DIR...
  python3 - "$@" <<'PY'
import base64, hashlib, json, os, sys
out = sys.argv[1]
for d in sys.argv[2:]:
    for root, _, files in os.walk(d):
        for f in files:
            if not f.lower().endswith(".gltf"): continue
            p = os.path.join(root, f)
            try:
                j = json.load(open(p, encoding="utf-8"))
                for b in j.get("buffers", []):
                    u = b.get("uri", "")
                    if u and not u.startswith("data:"):
                        raw = open(os.path.join(root, u), "rb").read()
                        b["uri"] = "data:application/octet-stream;base64," + base64.b64encode(raw).decode()
                j.pop("images", None)
                for m in j.get("materials", []): m.pop("pbrMetallicRoughness", None)
                t = json.dumps(j, separators=(",", ":")).encode()
            except (OSError, ValueError):
                continue
            if len(t) <= 65536:
                open(os.path.join(out, hashlib.md5(p.encode()).hexdigest()[:12] + "-" + f), "wb").write(t)
PY
}
# tet seeds: the unit cube in five tets in each format, behind its selector byte
tet_seeds() { # tet_seeds OUTDIR
  local P="0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n" T="0 1 3 4\n2 1 3 6\n5 4 1 6\n7 6 3 4\n1 3 4 6\n"
  printf '\000<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid"><UnstructuredGrid><Piece NumberOfPoints="8" NumberOfCells="5"><Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">\n'"$P"'</DataArray></Points><Cells><DataArray type="Int64" Name="connectivity" format="ascii">\n'"$T"'</DataArray><DataArray type="Int64" Name="offsets" format="ascii">4 8 12 16 20</DataArray><DataArray type="UInt8" Name="types" format="ascii">10 10 10 10 10</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>\n' > "$1/cube.vtu"
  printf '\001$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 8 1 8\n3 1 0 8\n1\n2\n3\n4\n5\n6\n7\n8\n'"$P"'$EndNodes\n$Elements\n2 6 1 6\n3 1 4 5\n1 1 2 4 5\n2 3 2 4 7\n3 6 5 2 7\n4 8 7 4 5\n5 2 4 5 7\n2 1 2 1\n6 1 3 2\n$EndElements\n' > "$1/cube.msh"
  printf '\0028 3 0 0\n0 0 0 0\n1 1 0 0\n2 1 1 0\n3 0 1 0\n4 0 0 1\n5 1 0 1\n6 1 1 1\n7 0 1 1\n# c\n|5 4 0\n0 0 1 3 4\n1 2 1 3 6\n2 5 4 1 6\n3 7 6 3 4\n4 1 3 4 6\n|1 1\n0 0 2 1 -1\n' > "$1/cube.node"
}
for t in $run_targets; do
  bin=$build/tests/fuzz/fuzz_$t
  seeds=$work/seeds/$t corpus=$work/corpus/$t artifacts=$work/artifacts/$t
  # a repeatable run starts from the seeds alone, as on a fresh machine
  [ -n "${CG_FUZZ_RUNS:-}" ] && rm -rf "$corpus"
  mkdir -p "$seeds" "$corpus" "$artifacts"
  # seeds by extension (case-insensitive: .STL exists in the corpus)
  case $t in probe|pipeline) exts="ply obj stl off glb";; gltf|tet|nurbs) exts="";; *) exts=$t;; esac
  for dir in "$data" "$root/data"; do
    [ -d "$dir" ] || continue
    for x in $exts; do
      find "$dir" -type f -iname "*.$x" -size -65537c -print0 2>/dev/null |
        while IFS= read -r -d '' f; do
          cp "$f" "$seeds/$(printf '%s' "$f" | md5sum | cut -c1-12)-$(basename "$f")"
        done
    done
  done
  case $t in gltf|probe|pipeline) gltf_seeds "$seeds" "$data" "$root/data";; esac
  # the corpus has no .cgv: small valid streams made from the format's description
  case $t in cgv) python3 "$root/tests/fuzz/cgv_seeds.py" "$seeds";; esac
  case $t in scalar) python3 "$root/tests/fuzz/scalar_seeds.py" "$seeds";; esac
  case $t in tet) tet_seeds "$seeds";; esac
  case $t in xyz) printf '# a cloud\n0 0 0\n1.5, 2, -3\n4\t5 6e-3\n' > "$seeds/cloud.xyz"
                  printf '0 0 1 0 0 1\n1 0 0 1 0 0\n' > "$seeds/normals.xyz";; esac
  case $t in nurbs) printf 'degree 2 1\nsize 3 2\nknots-u 0 0 0 1 1 1\n0 0 0 1\n0 1 0 1\n1 0 0 0.7\n1 1 0 0.7\n2 0 0 1\n2 1 0 1\n' > "$seeds/patch.txt"
                    printf '{"degree": [1, 1], "knots": [[0, 0, 1, 1], [0, 0, 1, 1]], "points": [[[0, 0, 0], [0, 1, 0, 2]], [[1, 0, 0], [1, 1, 1]]]}' > "$seeds/patch.json";; esac
  nseeds=$(find "$seeds" -type f | wc -l)
  dict=""
  [ -f "$root/tests/fuzz/$t.dict" ] && dict="-dict=$root/tests/fuzz/$t.dict"
  # CG_FUZZ_RUNS=N: a fixed number of runs from a fixed seed instead of a
  # time budget, so a CI run explores the same inputs every time (a time
  # budget makes the run depend on the machine's speed); the pipeline
  # harness is ~10x slower per input and gets a tenth
  budget="-max_total_time=$secs"
  if [ -n "${CG_FUZZ_RUNS:-}" ]; then
    runs=$CG_FUZZ_RUNS; [ "$t" = pipeline ] && runs=$((runs / 10))
    budget="-runs=$runs -seed=${CG_FUZZ_SEED:-1}"
  fi
  echo "fuzz: fuzz_$t, $budget ($nseeds seeds)"
  marker=$work/.start-$t
  touch "$marker"
  before=$(find "$artifacts" -type f | wc -l)
  # shellcheck disable=SC2086
  "$bin" $budget -max_len=65536 -rss_limit_mb=2048 -timeout=25 \
         -print_final_stats=1 -artifact_prefix="$artifacts/" $dict "$corpus" "$seeds" \
         >"$work/fuzz_$t.log" 2>&1
  rc=$?
  tail -n 12 "$work/fuzz_$t.log" | grep -E 'stat::number_of_executed_units|stat::peak_rss|Done' || true
  after=$(find "$artifacts" -type f | wc -l)
  if [ $rc -ne 0 ] || [ "$after" -gt "$before" ]; then
    status=1
    echo "fuzz: fuzz_$t FAILED (exit $rc); log: $work/fuzz_$t.log" >&2
    grep -E 'ERROR: |SUMMARY: |fuzz invariant broken|runtime error' "$work/fuzz_$t.log" | head -n 5 >&2
    find "$artifacts" -type f -newer "$marker" -print | sed 's/^/fuzz: reproducer: /' >&2
  fi
done
if [ $status -eq 0 ]; then echo "fuzz: no crash"; fi
exit $status
