# The installed library: `cmake --install` into a temporary prefix, then a
# tiny C program (reads a mesh, prints its face count) built against it
# with pkg-config and with a CMake project using find_package(cg); and
# every installed header compiles on its own.
. "$(dirname "$0")/common.bash"
need_bin cg-info
command -v cmake >/dev/null || skip "cmake not found"
P=$T/p
cmake --install "$BIN" --prefix "$P" >"$T/install.log" 2>&1
check "cmake --install into a temporary prefix ($(tail -1 "$T/install.log"))" test -d "$P/include/cg"
inc=$P/include/cg
pc=$(dirname "$(find "$P" -name cg.pc | head -1)")
cfg=$(dirname "$(find "$P" -name cgConfig.cmake | head -1)")
check "cg.pc installed" test -f "$pc/cg.pc"
check "cgConfig.cmake installed" test -f "$cfg/cgConfig.cmake"
check "no internal header installed" test -z "$(find "$inc" -name '*_internal.h')"

# the OpenVDB bridge is a module the installed commands load from libdir/cg
# (bridge/openvdb/cg_openvdb_load.c: beside the executable, its ../lib/cg, ...)
if [ -e "$BIN/libcg_openvdb.so" ]; then
  mod=$(find "$P" -path '*/cg/libcg_openvdb.so' | head -1)
  check "libcg_openvdb.so installed into libdir/cg (${mod:-none})" test -n "$mod"
  check "it exports the two functions alone" test "$(nm -D --defined-only "$mod" | awk '$2 == "T" {print $3}' | sort | tr '\n' ' ')" = "cg_openvdb_read cg_openvdb_write "
  printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n' > "$T/tet.ply"
  LD_DEBUG=files "$P/bin/cg-sdf" "$T/tet.ply" --resolution 16 -o "$T/tet.vdb" >/dev/null 2>"$T/ld.txt"
  check "the installed cg-sdf writes a .vdb" test -s "$T/tet.vdb"
  check "through the installed module ($(grep -o 'file=[^ ]*libcg_openvdb.so' "$T/ld.txt" | head -1))" \
    grep -q "file=$(cd "$(dirname "$mod")" && pwd -P)/libcg_openvdb.so " "$T/ld.txt"
fi

mesh=$LOCAL/spot.obj
want=$("$BIN/cg-info" --json "$mesh" | python3 -c "import json,sys; print(json.load(sys.stdin)['faces'])")
check "cg-info counts the faces of $mesh ($want)" test "${want:-0}" -gt 0
mkdir -p "$T/src"
cat > "$T/src/faces.c" <<'C'
#include "cg_io.h"
#include "cg_mesh.h"
#include <stdio.h>
int main(int argc, char **argv) {
    cg_mesh m;
    cg_error err = {0};
    if (argc < 2 || cg_read_file(argv[1], NULL, &m, &err) != CG_OK) {
        fprintf(stderr, "faces: %s\n", argc < 2 ? "usage: faces FILE" : err.msg);
        return 1;
    }
    printf("%u\n", m.nf);
    cg_mesh_free(&m);
    return 0;
}
C

# pkg-config
if command -v pkg-config >/dev/null; then
  flags=$(PKG_CONFIG_PATH=$pc pkg-config --cflags --libs cg 2>"$T/pc.err")
  check "pkg-config --cflags --libs cg ($(cat "$T/pc.err"))" test -n "$flags"
  incs=$(for w in $flags; do case $w in -I*) (cd "${w#-I}" 2>/dev/null && pwd -P);; esac; done)
  check "Cflags name $inc ($flags)" grep -qx "$(cd "$inc" && pwd -P)" <<<"$incs"
  # shellcheck disable=SC2086
  if cc -std=c11 -Wall -Werror "$T/src/faces.c" -o "$T/faces_pc" $flags 2>"$T/cc.err"; then ok
  else bad "pkg-config build: $(head -c 600 "$T/cc.err")"; fi
  check "pkg-config program: $want faces" test "$("$T/faces_pc" "$mesh" 2>&1)" = "$want"
else
  _part_missing data "pkg-config not installed"
fi

# find_package(cg)
mkdir -p "$T/proj"
cp "$T/src/faces.c" "$T/proj/"
cat > "$T/proj/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.18)
project(faces C)
find_package(cg 0.1 REQUIRED)
add_executable(faces faces.c)
target_link_libraries(faces PRIVATE cg::cg)
CM
if cmake -S "$T/proj" -B "$T/proj/b" -DCMAKE_PREFIX_PATH="$P" >"$T/cm.log" 2>&1 &&
   cmake --build "$T/proj/b" >>"$T/cm.log" 2>&1; then ok
else bad "find_package(cg) project: $(tail -c 800 "$T/cm.log")"; fi
check "find_package program: $want faces" test "$("$T/proj/b/faces" "$mesh" 2>&1)" = "$want"

# each installed header on its own, as C11 and as C++
n=0; nbad=0
for h in "$inc"/*.h; do
  n=$((n+1))
  printf '#include "%s"\n#include "%s"\nint cg_header_check;\n' "$(basename "$h")" "$(basename "$h")" > "$T/h.c"
  if ! cc -std=c11 -Wall -Werror -fsyntax-only -I"$inc" "$T/h.c" 2>"$T/h.err"; then
    nbad=$((nbad+1)); bad "$(basename "$h") alone (C11): $(head -c 300 "$T/h.err")"
  fi
  if command -v c++ >/dev/null && ! c++ -std=c++17 -fsyntax-only -x c++ -I"$inc" "$T/h.c" 2>"$T/h.err"; then
    nbad=$((nbad+1)); bad "$(basename "$h") alone (C++): $(head -c 300 "$T/h.err")"
  fi
done
check "$n installed headers compile alone ($nbad failures)" test "$n" -gt 10 -a "$nbad" = 0
finish
