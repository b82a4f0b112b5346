# cg-batch: a pipeline over a folder tree of corpus meshes with corrupt ones
# mixed in (every input logged, the corrupt ones failed with their message,
# exit 1, originals untouched, no temporary files left); the same bytes with
# -j1 and -j2; a timeout, a crash and a memory limit stop one input only;
# an interrupted run completed by --resume gives the same outputs, and a
# second --resume does nothing; pipelines of anything but cg commands are
# refused.
. "$(dirname "$0")/common.bash"
need_bin cg-batch cg-repair cg-simplify cg-info
need_data broken/trimesh_bunny.ply csg/ballA.off large/stanford_dragon_vrip.ply
PIPE='cg-repair | cg-simplify --ratio 0.5'
B="$BIN/cg-batch"

expect_exit 0 "$B" --help
expect_exit 2 "$B" "$PIPE" -o "$T/x/"
check "usage: nothing made" test ! -e "$T/x"

# refused pipelines: exit 2, the word named, nothing made
mkdir -p "$T/one" && cp "$DATA/csg/ballA.off" "$T/one/"
for bad in 'sh -c true' 'cg-repair | sh' 'cat' 'cg-nosuch' 'cg-repair | cg-batch x' 'cg-repair ; rm x' 'cg-repair -o x.ply' 'cg-repair |'; do
  expect_exit 2 "$B" "$bad" "$T/one" -o "$T/r/"
  word=${bad%% *}; [ "$bad" = 'cg-repair | sh' ] && word=sh; [ "$bad" = 'cg-repair | cg-batch x' ] && word=cg-batch
  case $bad in *';'*|*' -o '*|*'|') word=;; esac
  [ -n "$word" ] && check "refusal names '$word'" grep -q "'$word" "$T/err"
done
check "refused: nothing made" test ! -e "$T/r"

# the input tree: the broken corpus (a folder level deeper for some), the
# CSG balls, a truncated copy and a garbage file with a mesh extension
mkdir -p "$T/in/sub/deeper"
for f in "$DATA"/broken/*; do
  case $f in *.stl|*.STL|*.obj|*.off|*.ply|*.glb) cp "$f" "$T/in/";; esac
done
cp "$DATA"/broken/*.mtl "$T/in/" 2>/dev/null
mv "$T"/in/cgal_* "$T/in/sub/"
cp "$DATA"/csg/*.off "$T/in/sub/deeper/"
head -c 3000 "$DATA/csg/ballA.off" > "$T/in/sub/truncated.off"
printf 'this is not a mesh\n' > "$T/in/garbage.stl"
echo "not a mesh, not an input" > "$T/in/readme.txt"
(cd "$T/in" && find . -type f | sort | xargs sha256sum) > "$T/in.sums"
nin=$(cd "$T/in" && find . -type f ! -name '*.txt' ! -name '*.mtl' | wc -l)
check "a few dozen inputs" test "$nin" -ge 30

expect_exit 1 "$B" -j2 "$PIPE" "$T/in" -o "$T/o2/" --log "$T/log2.jsonl"
cp "$T/err" "$T/err2"
check "every input logged once" test "$(wc -l < "$T/log2.jsonl")" = "$nin"
check "log is JSON lines" python3 -c '
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
keys = {"input", "output", "status", "exit", "signal", "stage", "message", "seconds"}
assert all(keys <= set(r) for r in rows), rows[0]
assert all(r["status"] in ("ok", "failed") for r in rows), [r for r in rows if r["status"] not in ("ok", "failed")]
ok = [r for r in rows if r["status"] == "ok"]
assert len(ok) >= 25, len(ok)
assert all(r["message"] for r in rows if r["status"] != "ok")' "$T/log2.jsonl"
for f in truncated.off garbage.stl; do
  check "$f failed with exit 3 and its message" python3 -c '
import json, sys
r = [json.loads(l) for l in open(sys.argv[1]) if sys.argv[2] in json.loads(l)["input"]][0]
assert r["status"] == "failed" and r["exit"] == 3 and r["stage"] == 1, r
assert sys.argv[2] in r["message"], r' "$T/log2.jsonl" "$f"
  check "$f named on stderr" grep -q "$f" "$T/err2"
done
check "summary on stderr" grep -q "inputs: .* ok, .* failed" "$T/err2"
check "the folder tree mirrored" test -s "$T/o2/sub/deeper/ballA.ply" -a -s "$T/o2/sub/cgal_cube-shuffled.ply"
check "outputs named .ply" test -s "$T/o2/trimesh_bunny.ply"
check "no output for bad input" test ! -e "$T/o2/sub/truncated.ply" -a ! -e "$T/o2/garbage.ply"
mkdir -p "$T/lone/deep/er" && cp "$T/in/garbage.stl" "$T/lone/deep/er/"
expect_exit 1 "$B" -q 'cg-repair' "$T/lone" -o "$T/olone/"
check "a failed input leaves no empty folder" test -z "$(find "$T/olone" -mindepth 1 ! -path '*/.cg-batch*')"
check "ok outputs exist, failed do not" python3 -c '
import json, os, sys
for l in open(sys.argv[1]):
    r = json.loads(l)
    assert os.path.exists(r["output"]) == (r["status"] == "ok"), r' "$T/log2.jsonl"
expect_exit 0 "$BIN/cg-info" --json "$T/o2/sub/deeper/ballA.ply"
check "outputs are meshes" test "$(json "$T/out" "j['closed']")" = True
check "originals untouched" sh -c "cd '$T/in' && sha256sum -c --quiet '$T/in.sums'"
check "no temporary files left" test -z "$(find "$T/o2" "$T/in" -name '.*' ! -name .cg-batch ! -name state.jsonl)"

# -j1: the same bytes
expect_exit 1 "$B" -j1 -q "$PIPE" "$T/in" -o "$T/o1/"
check "-j1 and -j2 give the same bytes" diff -r -x .cg-batch "$T/o1" "$T/o2"
check "--quiet is quiet" test ! -s "$T/err"

# --defects: the log's counts before and after are cg-check's
expect_exit 0 "$B" -q --defects 'cg-repair' "$T/in/sub/cgal_blobby_3cc.off" -o "$T/od/" --log "$T/logd.jsonl"
"$BIN/cg-check" --json "$T/in/sub/cgal_blobby_3cc.off" > "$T/before.json"
"$BIN/cg-check" --json "$T/od/cgal_blobby_3cc.ply" > "$T/after.json"
check "--defects: cg-check's counts before and after" python3 -c '
import json, sys
r = json.loads(open(sys.argv[1]).readline())["defects"]
b, a = json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
for k in r["before"]:
    assert r["before"][k] == b[k] and r["after"][k] == a[k], (k, r, b[k], a[k])
assert r["before"]["boundary_edges"] > 0' "$T/logd.jsonl" "$T/before.json" "$T/after.json"

# -f obj, --list, single files
printf '%s\n' "$T/in/trimesh_bunny.ply" "# a comment" "" "$T/in/sub/deeper/ballB.off" > "$T/list"
expect_exit 0 "$B" -q 'cg-repair' --list "$T/list" "$T/in/sub/deeper/ballA.off" -o "$T/of/" -f obj
check "--list and files, -f obj" test -s "$T/of/trimesh_bunny.obj" -a -s "$T/of/ballB.obj" -a -s "$T/of/ballA.obj"
check "-f obj writes OBJ" grep -q '^f ' "$T/of/ballA.obj"

# a full disk: the input fails with the write error, nothing is left
full=$T/full; mkdir -p "$full"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=64k tmpfs "$full" 2>/dev/null; then
  trap 'umount "$full" 2>/dev/null; rm -rf "$T"' EXIT
  mkdir -p "$T/fin" && cp "$DATA/broken/trimesh_bunny.ply" "$T/fin/"
  expect_exit 1 "$B" 'cg-repair' "$T/fin" -o "$full/o/" --log "$T/logf.jsonl"
  check "full disk: failed with the write error" grep -q '"failed".*No space left' "$T/logf.jsonl"
  check "full disk: no output, no temporary file" test -z "$(find "$full/o" -type f ! -name state.jsonl)"
  umount "$full"
else
  _part_missing data "full-disk check needs root (a 64k tmpfs)"
fi

# a missing input: failed with exit 3, named; the others done
expect_exit 1 "$B" -q 'cg-repair' "$T/nosuch.off" "$T/one/ballA.off" -o "$T/omiss/" --log "$T/logmiss.jsonl"
check "a missing input fails with exit 3, named" python3 -c '
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
assert rows[0]["status"] == "failed" and rows[0]["exit"] == 3 and "nosuch.off" in rows[0]["message"], rows
assert rows[1]["status"] == "ok", rows' "$T/logmiss.jsonl"

# the output folder may not be an input folder
expect_exit 4 "$B" 'cg-repair' "$T/one" -o "$T/one"
check "refused: input untouched" test "$(ls "$T/one")" = ballA.off

# timeout: the dragon cannot be repaired and simplified in 1.5 s (the ball can); the others go on
mkdir -p "$T/big"
cp "$DATA/large/stanford_dragon_vrip.ply" "$T/big/"
cp "$DATA/csg/ballA.off" "$T/big/"
expect_exit 1 "$B" -j2 --timeout 1.5 "$PIPE" "$T/big" -o "$T/ot/" --log "$T/logt.jsonl"
check "timeout reported, the rest done" python3 -c '
import json, sys
rows = {r["input"].split("/")[-1]: r for r in map(json.loads, open(sys.argv[1]))}
assert rows["stanford_dragon_vrip.ply"]["status"] == "timeout" and rows["stanford_dragon_vrip.ply"]["signal"] == 9, rows
assert rows["ballA.off"]["status"] == "ok", rows' "$T/logt.jsonl"
check "no timed-out output" test ! -e "$T/ot/stanford_dragon_vrip.ply" -a -s "$T/ot/ballA.ply"
check "no temporary files after a timeout" test -z "$(find "$T/ot" -name '.*.??????')"

# a memory limit: the dragon's stage fails (out of memory), the rest go on
expect_exit 1 "$B" -j2 --mem-limit 100M 'cg-repair' "$T/big" -o "$T/om/" --log "$T/logm.jsonl"
check "memory limit reported, the rest done" python3 -c '
import json, sys
rows = {r["input"].split("/")[-1]: r for r in map(json.loads, open(sys.argv[1]))}
d = rows["stanford_dragon_vrip.ply"]
assert d["status"] in ("failed", "crashed") and d["message"], d
assert rows["ballA.off"]["status"] == "ok", rows' "$T/logm.jsonl"

# a crash: a stage that dies of SIGSEGV (a stand-in cg command beside a copy of cg-batch)
mkdir -p "$T/bin"
cp "$B" "$T/bin/"
ln -s "$(cd "$BIN" && pwd)/cg-repair" "$T/bin/cg-repair"
printf '#!/bin/sh\ncase "$*" in *ballB*) kill -SEGV $$;; esac\nexec cat "$2"\n' > "$T/bin/cg-crashy"
chmod +x "$T/bin/cg-crashy"
expect_exit 1 "$T/bin/cg-batch" 'cg-crashy | cg-repair' "$T/in/sub/deeper" -o "$T/oc/" --log "$T/logc.jsonl"
check "a crash is reported with its signal" python3 -c '
import json, sys
rows = {r["input"].split("/")[-1]: r for r in map(json.loads, open(sys.argv[1]))}
assert rows["ballB.off"]["status"] == "crashed" and rows["ballB.off"]["signal"] == 11 and rows["ballB.off"]["stage"] == 1, rows
assert rows["ballA.off"]["status"] == "ok", rows' "$T/logc.jsonl"

# interrupt and resume: the same outputs as the uninterrupted run
mkdir -p "$T/clean"
for f in "$DATA"/broken/*.stl "$DATA"/broken/*.off "$DATA"/csg/*.off; do cp "$f" "$T/clean/"; done
"$B" -q -j2 'cg-repair' "$T/clean" -o "$T/full/"
check "the clean set all succeeds" test $? = 0
# (a background job of a script starts with SIGINT ignored: give it back)
env --default-signal=INT "$B" -q -j1 'cg-repair' "$T/clean" -o "$T/part/" --log "$T/logi.jsonl" 2>"$T/erri" &
pid=$!
sleep 0.4
kill -INT $pid
wait $pid
st=$?
check "interrupted: dies of SIGINT (130)" test "$st" = 130
check "interrupted: some inputs logged interrupted" grep -q '"interrupted"' "$T/logi.jsonl"
check "interrupted: no partial output" test -z "$(find "$T/part" -name '.*.??????')"
check "interrupted: not all done" test "$(ls "$T/part" | wc -l)" -lt "$(ls "$T/full" | wc -l)"
expect_exit 0 "$B" -j2 --resume 'cg-repair' "$T/clean" -o "$T/part/" --log "$T/logr.jsonl"
check "resume skipped what was done" grep -q '"skipped"' "$T/logr.jsonl"
check "resume completes: the same outputs" diff -r -x .cg-batch "$T/full" "$T/part"
expect_exit 0 "$B" -j2 --resume 'cg-repair' "$T/clean" -o "$T/part/" --log "$T/logr2.jsonl"
check "a second resume does nothing" test "$(grep -c '"skipped"' "$T/logr2.jsonl")" = "$(ls "$T/clean" | wc -l)"
# a changed input or pipeline is done again
cp "$DATA/csg/ballB.off" "$T/clean/ballA.off"
expect_exit 0 "$B" -j2 --resume 'cg-repair' "$T/clean" -o "$T/part/" --log "$T/logr3.jsonl"
check "a changed input is redone" test "$(grep -c '"ok"' "$T/logr3.jsonl")" = 1
expect_exit 0 "$B" -j2 --resume 'cg-repair --no-fill' "$T/clean" -o "$T/part/" --log "$T/logr4.jsonl"
check "a changed pipeline redoes all" test "$(grep -c '"skipped"' "$T/logr4.jsonl")" = 0
finish
