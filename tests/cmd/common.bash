# Shared helpers for the command tests (sourced, not run).
set -u
BIN=${CG_BIN:?CG_BIN must point at the build directory}
DATA=${CG_DATA:-$(dirname "$0")/../../../shared/data}
LOCAL=${CG_LOCAL_DATA:-$(dirname "$0")/../../data}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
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
finish() { echo "$pass passed, $fail failed"; [ "$fail" = 0 ]; }
