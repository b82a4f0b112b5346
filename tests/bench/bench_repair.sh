#!/bin/sh
# Repair benchmark: cg-repair vs admesh vs the CGAL pipeline driver on every
# broken corpus asset, judged the same way (see repair_judge.py and
# tests/bench/README.md).  Run on demand, not in ctest:
#   tests/bench/bench_repair.sh [BUILD_DIR] [--keep DIR] [--json FILE] [--only NAME]
#                               [--tools cg-repair,admesh,cgal]
# BUILD_DIR defaults to $CG_BIN, else ./build.  The corpus is $CG_DATA,
# else ../shared/data next to the repository.
here=$(dirname "$0")
exec python3 "$here/repair_judge.py" "$@"
