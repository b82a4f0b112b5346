# Shared helpers for the command tests (sourced, not run).
#
# Skips are not passes: `skip WHY` prints and exits 77 (ctest's
# SKIP_RETURN_CODE, shown as skipped); `need_data [REL...]` skips when the
# corpus (or one of the named files in it) is absent, `need_bin CMD...`
# when a command was not built, `need_bridge NAME TEST-COMMAND...` when a
# bridge-backed feature is missing.  Under CG_REQUIRE_DATA=1 /
# CG_REQUIRE_BRIDGES=1 (set by CI through scripts/test.sh) a missing corpus
# or bridge is a failure (exit 1) instead.  `finish` fails when no check ran.
set -u
BIN=${CG_BIN:?CG_BIN must point at the build directory}
DATA=${CG_DATA:-$(dirname "$0")/../../../shared/data}
LOCAL=${CG_LOCAL_DATA:-$(dirname "$0")/../../data}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0; skipped=0
ok()   { pass=$((pass+1)); }
bad()  { fail=$((fail+1)); echo "FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
  local d=$1; shift
  if "$@"; then ok; else bad "$d"; fi
}
expect_exit() { # expect_exit CODE COMMAND...
  local want=$1; shift
  "$@" >"$T/out" 2>"$T/err"; local got=$?
  if [ "$got" = "$want" ]; then ok; else bad "exit $got, wanted $want: $* ($(head -c 300 "$T/err"))"; fi
}
json() { # json FILE EXPR  -> prints python expression over the parsed JSON 'j'
  python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"
}
_flag_on() { local v=${!1:-}; [ -n "$v" ] && [ "$v" != 0 ]; }
skip() { # skip WHY: the rest of the script is skipped (exit 77; 1 when a check already failed)
  echo "SKIP: $*" >&2
  echo "$pass passed, $fail failed, skipped: $*"
  [ "$fail" = 0 ] || exit 1
  exit 77
}
_missing() { # _missing KIND(data|bridge) WHY: skip, or fail when required
  local var=CG_REQUIRE_DATA; [ "$1" = bridge ] && var=CG_REQUIRE_BRIDGES
  if _flag_on $var; then
    echo "FAIL: $2 ($var=1: a missing $1 is an error here)" >&2
    echo "$pass passed, $((fail+1)) failed"
    exit 1
  fi
  skip "$2"
}
_part_missing() { # _part_missing KIND WHY: one part skipped (the script goes on), or a failure when required
  local var=CG_REQUIRE_DATA; [ "$1" = bridge ] && var=CG_REQUIRE_BRIDGES
  if _flag_on $var; then bad "$2 ($var=1)"; else skipped=$((skipped+1)); echo "SKIP (part): $2" >&2; fi
}
have_data() { # have_data REL...: 0 when every named corpus file exists; else the part is skipped: `if have_data x; then`
  local f
  for f in "$@"; do [ -e "$DATA/$f" ] || { _part_missing data "corpus file $DATA/$f absent"; return 1; }; done
}
have_bridge() { # have_bridge NAME COMMAND...: 0 when COMMAND succeeds (the feature is built); else the part is skipped
  local n=$1; shift
  "$@" >/dev/null 2>&1 || { _part_missing bridge "$n bridge not built"; return 1; }
}
need_data() { # need_data [REL...]: the corpus, and each named file in it
  [ -d "$DATA" ] || _missing data "corpus $DATA absent"
  local f
  for f in "$@"; do [ -e "$DATA/$f" ] || _missing data "corpus file $DATA/$f absent"; done
}
need_bin() { # need_bin CMD...: built commands (a missing one is a broken build: skip only outside CI)
  local c
  for c in "$@"; do [ -x "$BIN/$c" ] || _missing bridge "$BIN/$c not built"; done
}
need_bridge() { # need_bridge NAME COMMAND...: COMMAND succeeds when the bridge is built
  local n=$1; shift
  "$@" >/dev/null 2>&1 || _missing bridge "$n bridge not built"
}
finish() {
  echo "$pass passed, $fail failed, $skipped parts skipped"
  if [ $((pass + fail)) = 0 ]; then
    [ "$skipped" -gt 0 ] && exit 77
    echo "FAIL: no check ran" >&2; exit 1
  fi
  [ "$fail" = 0 ]
}
# PNG decoding for the command tests: png.py in this directory (python3,
# zlib only), imported by `python3 -c` snippets through PYTHONPATH.
export PYTHONPATH="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)${PYTHONPATH:+:$PYTHONPATH}"
