#!/bin/bash
# The motion database built by 2 MPI ranks (segue build --mpi) equals, table by table and byte by
# byte, the one a single process builds; so does one built with a different thread count.
# Usage: mpi_build.sh SEGUE MPIRUN
set -euo pipefail
segue=$1
mpirun=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$segue" sample "$work/clips" >/dev/null
"$segue" build "$work/one.db" "$work/clips" --jobs 1 >/dev/null
"$segue" build "$work/two.db" "$work/clips" --jobs 2 >/dev/null
# Open MPI's own allocations (its plugins, its op tables) are never freed: under the sanitizer
# build LeakSanitizer reports them at exit, so leak checking is off for the ranks only.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
"$mpirun" --allow-run-as-root --oversubscribe -x ASAN_OPTIONS -np 2 "$segue" build "$work/mpi.db" "$work/clips" --mpi --jobs 1 >"$work/mpi.out"
cat "$work/mpi.out"
python3 - "$work/one.db" "$work/two.db" "$work/mpi.db" <<'PY'
import sqlite3, sys
def tables(path):
    c = sqlite3.connect(path)
    out = {}
    for (name,) in c.execute("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name"):
        out[name] = c.execute(f"SELECT * FROM {name} ORDER BY 1, 2").fetchall()
    return out
ref = tables(sys.argv[1])
assert ref["transitions"], "no transitions in the single-process database"
for other in sys.argv[2:]:
    t = tables(other)
    assert t.keys() == ref.keys(), (other, t.keys(), ref.keys())
    for name in ref:
        if t[name] != ref[name]:
            sys.exit(f"{other}: table {name} differs from the single-process build")
print(f"same database from 1 process, 2 threads and 2 MPI ranks: {len(ref['transitions'])} transitions, {len(ref['frames'])} frames")
PY
