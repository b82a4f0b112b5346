#!/usr/bin/env bash
# The promises of cg(7) that every command keeps, end to end: no input is
# overwritten, a full disk or a signal leaves no partial file, verdicts
# agree with the results, a broken pipe ends quietly, a terminal stdin gets
# usage, attached option values work, progress shows on a terminal only.
. "$(dirname "$0")/common.bash"
need_bin cg-convert cg-repair cg-simplify cg-subdivide cg-strip cg-render cg-lod cg-info cg-check cg-transform cg-scene
cp "$LOCAL/bunny_lowres.obj" "$T/a.obj"
"$BIN/cg-convert" "$T/a.obj" -o "$T/a.ply"
writers=("cg-convert" "cg-repair -q" "cg-simplify -q --ratio 0.5" "cg-subdivide --levels 1" "cg-strip -q"
         "cg-render" "cg-lod -q --levels 1,0.5" "cg-transform -q --scale 2" "cg-scene flatten -q")
same() { cmp -s "$1" "$2"; }

# 1. no command overwrites its input: -o naming it, through a symlink, a
# hard link, or as the file behind stdin; exit 4, the input unchanged
for w in "${writers[@]}"; do
  exe=${w%% *}
  for how in same symlink hardlink; do
    cp "$T/a.ply" "$T/in.ply"; rm -f "$T/link.ply"
    case $how in
      same) o=$T/in.ply ;;
      symlink) ln -s "$T/in.ply" "$T/link.ply"; o=$T/link.ply ;;
      hardlink) ln "$T/in.ply" "$T/link.ply"; o=$T/link.ply ;;
    esac
    # shellcheck disable=SC2086
    $BIN/$w "$T/in.ply" -o "$o" >/dev/null 2>"$T/err"; rc=$?
    check "$exe -o $how input: exit $rc (want 4)" [ $rc = 4 ]
    check "$exe -o $how input: the input is unchanged" same "$T/in.ply" "$T/a.ply"
    check "$exe -o $how input: the message says why" grep -q "refusing to overwrite" "$T/err"
  done
done
cp "$T/a.ply" "$T/in.ply"
expect_exit 4 sh -c "'$BIN/cg-convert' -o '$T/in.ply' < '$T/in.ply'"
check "stdin's file is unchanged" same "$T/in.ply" "$T/a.ply"
# the depth and normal images of cg-render are outputs too
expect_exit 4 "$BIN/cg-render" "$T/in.ply" -o "$T/x.png" --depth "$T/in.ply"
check "--depth naming the input leaves it" same "$T/in.ply" "$T/a.ply"
# --force allows it, and the result is the new content
expect_exit 0 "$BIN/cg-convert" --force "$T/in.ply" -f obj -o "$T/in.ply"
check "--force replaced the input with OBJ" grep -q "^v " "$T/in.ply"
# an output folder that is an input folder
mkdir -p "$T/assets"; cp "$LOCAL/block_hole.stl" "$T/assets/"
expect_exit 4 "$BIN/cg-repair" -q -o "$T/assets" "$T/assets"

# 2. a failed write leaves nothing: a read-only folder, and a full disk
mkdir -p "$T/ro"; chmod 555 "$T/ro"
if [ "$(id -u)" != 0 ]; then
  for w in "${writers[@]}"; do
    exe=${w%% *}; o=$T/ro/out.ply; [ "$exe" = cg-render ] && o=$T/ro/out.png; [ "$exe" = cg-lod ] && o=$T/ro/lod
    # shellcheck disable=SC2086
    $BIN/$w "$T/a.ply" -o "$o" >/dev/null 2>"$T/err"; rc=$?
    check "$exe into a read-only folder: exit $rc (want 4)" [ $rc = 4 ]
    check "$exe into a read-only folder: nothing left" [ -z "$(ls -A "$T/ro")" ]
  done
fi
chmod 755 "$T/ro"
full=$T/full; mkdir -p "$full"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=64k tmpfs "$full" 2>/dev/null; then
  trap 'umount "$full" 2>/dev/null; rm -rf "$T"' EXIT
  "$BIN/cg-subdivide" --levels 2 "$T/a.ply" -o "$T/big.ply"   # 470 KB: does not fit
  for w in "${writers[@]}"; do
    exe=${w%% *}; o=$full/out.ply
    [ "$exe" = cg-render ] && o=$full/out.png && w="cg-render --size 2048x2048"
    [ "$exe" = cg-lod ] && o=$full/lod
    # shellcheck disable=SC2086
    $BIN/$w "$T/big.ply" -o "$o" >/dev/null 2>"$T/err"; rc=$?
    check "$exe on a full disk: exit $rc (want 4)" [ $rc = 4 ]
    check "$exe on a full disk: nothing left ($(ls -A "$full" | tr '\n' ' '))" [ -z "$(ls -A "$full")" ]
    check "$exe on a full disk: says why" grep -q "No space left on device" "$T/err"
    rm -rf "${full:?}"/* "$full"/.[!.]* 2>/dev/null
  done
  # an old file at the target survives a failed write
  echo "old" > "$full/keep.ply"
  "$BIN/cg-convert" "$T/big.ply" -o "$full/keep.ply" >/dev/null 2>&1
  check "a failed write keeps the old file" [ "$(cat "$full/keep.ply")" = old ]
  check "and no temporary file" [ "$(ls -A "$full")" = keep.ply ]
  umount "$full"
else
  _part_missing data "full-disk checks need root (mount -t tmpfs)"
fi
# stdout to a full device names the errno
expect_exit 4 sh -c "'$BIN/cg-convert' '$T/a.ply' -o - > /dev/full"
check "/dev/full: the message names ENOSPC" grep -q "No space left on device" "$T/err"

# 3. a signal removes the temporary file: SIGTERM while writing into a FIFO-
# slow target is hard to time, so stop a long subdivision and look
cp "$T/a.ply" "$T/s.ply"
"$BIN/cg-subdivide" --levels 6 "$T/s.ply" -o "$T/sub/out.ply" >/dev/null 2>&1 # no such folder: exit 4
check "a missing output folder: no file" [ ! -e "$T/sub" ]
mkdir -p "$T/sig"
env --default-signal=TERM "$BIN/cg-subdivide" --levels 7 "$T/s.ply" -o "$T/sig/out.ply" >/dev/null 2>&1 &
pid=$!; sleep 1; kill -TERM $pid 2>/dev/null; wait $pid; rc=$?
check "SIGTERM: status 143 ($rc)" [ $rc = 143 ]
check "SIGTERM: nothing left in the folder ($(ls -A "$T/sig" | tr '\n' ' '))" [ -z "$(ls -A "$T/sig")" ]

# 4. stopping a batch stops its workers, and no output appears after
if have_data large/stanford_dragon_vrip.ply; then
  mkdir -p "$T/bin" "$T/bout"
  for k in 1 2 3; do ln -s "$DATA/large/stanford_dragon_vrip.ply" "$T/bin/d$k.ply"; done
  env --default-signal=INT "$BIN/cg-repair" -q -j 2 -o "$T/bout/" "$T/bin" >/dev/null 2>&1 &
  pid=$!; sleep 2; kill -INT $pid; wait $pid; rc=$?
  check "SIGINT to a batch: status 130 ($rc)" [ $rc = 130 ]
  sleep 0.5
  left=$(pgrep -f "$T/bin" | tr '\n' ' ')
  check "SIGINT to a batch: no worker left ($left)" [ -z "$left" ]
  [ -n "$left" ] && kill $left 2>/dev/null
  n1=$(ls -A "$T/bout" | wc -l); sleep 1; n2=$(ls -A "$T/bout" | wc -l)
  check "SIGINT to a batch: no output after ($n1 -> $n2)" [ "$n1" = "$n2" ]
  check "SIGINT to a batch: no temporary file" [ -z "$(ls -A "$T/bout" | grep '^\.')" ]
fi

# 5. verdicts: "ok" exactly when the result passes every rule; the word
# never contradicts the JSON's own facts
if have_data broken; then
  for f in admesh_block_fill-holes-bad.stl cgal_elephant-with-holes.off trimesh_soup.stl draco_test_nm.obj \
           openscad_issue1580-back-to-back.stl assimp_sphereWithHole.stl; do
    [ -e "$DATA/broken/$f" ] || { bad "corpus file broken/$f absent"; continue; }
    "$BIN/cg-repair" --closed --json "$DATA/broken/$f" -o "$T/v.ply" >"$T/v.json" 2>/dev/null; rc=$?
    "$BIN/cg-check" --json "$T/v.ply" >"$T/vc.json" 2>/dev/null
    r=$(python3 - "$T/v.json" "$T/vc.json" "$rc" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); c = json.load(open(sys.argv[2])); rc = int(sys.argv[3])
a = j["after"]; res = j["result"]
errs = []
if (res == "ok") != (rc == 0): errs.append("result %s with exit %d under --closed" % (res, rc))
if res == "open" and a.get("closed"): errs.append('"result":"open" next to "closed":true')
if res == "ok" and not (c.get("closed") and c.get("manifold") and c.get("oriented") and (c.get("volume") or 0) > 0):
    errs.append("ok but cg-check says closed=%s manifold=%s oriented=%s volume=%s" % (
        c.get("closed"), c.get("manifold"), c.get("oriented"), c.get("volume")))
print("; ".join(errs) or "agree")
PY
)
    check "$f: verdict: $r" [ "$r" = agree ]
  done
fi

# 6. a broken pipe ends quietly with SIGPIPE's status
if have_data large/stanford_dragon_vrip.ply; then
  bash -c "set -o pipefail; '$BIN/cg-convert' '$DATA/large/stanford_dragon_vrip.ply' -f obj 2>'$T/pipe.err' | head -c 100 >/dev/null"
  rc=$?
  check "broken pipe: status 141 ($rc)" [ $rc = 141 ]
  check "broken pipe: nothing on stderr" [ ! -s "$T/pipe.err" ]
fi

# 7. stdin on a terminal: usage, not a wait; progress only on a terminal
tty_run() { # tty_run SECONDS CMD...: run with stdin and stderr on a pty; prints the exit code, then stderr
  python3 - "$@" <<'PY'
import os, pty, subprocess, sys
secs = float(sys.argv[1]); m, s = pty.openpty()
try:
    p = subprocess.run(sys.argv[2:], stdin=s, stdout=subprocess.DEVNULL, stderr=s, timeout=secs)
    rc = p.returncode
except subprocess.TimeoutExpired:
    rc = "timeout"
os.close(s); out = b""
os.set_blocking(m, False)
try:
    while True:
        b = os.read(m, 65536)
        if not b: break
        out += b
except (BlockingIOError, OSError):
    pass
print(rc); sys.stdout.write(out.decode("utf-8", "replace"))
PY
}
for exe in cg-info cg-check cg-convert cg-repair cg-simplify cg-render; do
  out=$(tty_run 5 "$BIN/$exe")
  check "$exe with a terminal stdin: exit 2, not a wait ($(echo "$out" | head -1))" [ "$(echo "$out" | head -1)" = 2 ]
  check "$exe with a terminal stdin: says so" grep -q "stdin is a terminal" <<<"$out"
done
out=$(tty_run 5 "$BIN/cg-transform" --scale 2)
check "cg-transform with a terminal stdin: exit 2, not a wait ($(echo "$out" | head -1))" [ "$(echo "$out" | head -1)" = 2 ]
check "cg-transform with a terminal stdin: says so" grep -q "stdin is a terminal" <<<"$out"
out=$(tty_run 5 "$BIN/cg-scene" list)
check "cg-scene list with a terminal stdin: exit 2, not a wait ($(echo "$out" | head -1))" [ "$(echo "$out" | head -1)" = 2 ]
check "cg-scene list with a terminal stdin: says so" grep -q "stdin is a terminal" <<<"$out"
out=$(tty_run 60 "$BIN/cg-lod" "$T/a.ply" --levels 1,0.5,0.2 -o "$T/lodp")
check "cg-lod on a terminal shows progress" grep -q "level 2 of 3" <<<"$out"
out=$(tty_run 60 "$BIN/cg-lod" -q "$T/a.ply" --levels 1,0.5,0.2 -o "$T/lodq")
check "cg-lod --quiet on a terminal is silent ($(echo "$out" | tail -n +2 | head -c 80))" [ -z "$(echo "$out" | tail -n +2)" ]
"$BIN/cg-lod" "$T/a.ply" --levels 1,0.5 -o "$T/lodn" 2>"$T/lod.err"
check "cg-lod without a terminal draws no progress line" bash -c "! grep -q $'\r' '$T/lod.err'"

# 8. option values attached: -j2, --ratio=0.5, -oFILE
expect_exit 0 "$BIN/cg-repair" -q -j2 -o "$T/j2/" "$T/assets"
check "-j2: the batch wrote its output" [ -s "$T/j2/block_hole.stl" ]
expect_exit 0 "$BIN/cg-simplify" -q --ratio=0.5 "$T/a.ply" -o"$T/r.ply"
n=$("$BIN/cg-info" --json "$T/r.ply" | python3 -c "import json,sys; print(json.load(sys.stdin)['faces'])")
check "--ratio=0.5 halves the faces ($n of 3674)" [ "$n" -ge 1800 ] && [ "$n" -le 1860 ]
expect_exit 0 "$BIN/cg-transform" -q --scale=2 --translate=-1,0,0 "$T/a.ply" -o"$T/t.ply"
expect_exit 0 "$BIN/cg-transform" -q --scale 2 --translate -1,0,0 "$T/a.ply" -o "$T/t2.ply"
check "--scale=2 --translate=-1,0,0 as the detached form" cmp -s "$T/t.ply" "$T/t2.ply"
expect_exit 0 "$BIN/cg-scene" instance -q "$T/a.ply" --at=1,0,0 --scale=2 --name=x -o"$T/i.glb"
expect_exit 0 "$BIN/cg-scene" instance -q "$T/a.ply" --at 1,0,0 --scale 2 --name x -o "$T/i2.glb"
check "cg-scene --at=1,0,0 --scale=2 as the detached form" cmp -s "$T/i.glb" "$T/i2.glb"
finish
