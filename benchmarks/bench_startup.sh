#!/usr/bin/env bash
# Start-up cost of the command line: median wall time of `segue --help` and `segue info` on a small
# file over 40 runs each (warm page cache, one process at a time), and the shared objects each
# program loads (the dynamic loader's own list). With a second binary (an older build), both are
# measured in the same run and the ratio printed.
#   benchmarks/bench_startup.sh build/release/segue [OLD_SEGUE]
set -euo pipefail
new=$(realpath "${1:?usage: bench_startup.sh SEGUE [BASELINE_SEGUE]}")
old=${2:+$(realpath "$2")}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$new" sample "$work" >/dev/null
python3 - "$work/walk.bvh" "$new" ${old:+"$old"} <<'PY'
import os, statistics, subprocess, sys, time
bvh, bins = sys.argv[1], sys.argv[2:]
def median_ms(cmd, n=40):
    xs = []
    for _ in range(n):
        t = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        xs.append(time.perf_counter() - t)
    return statistics.median(xs) * 1e3
def libs(path):
    out = subprocess.run([path], env=dict(os.environ, LD_TRACE_LOADED_OBJECTS="1"), capture_output=True, text=True).stdout
    return len([l for l in out.splitlines() if l.strip()])
res = {}
for b in bins:
    res[b] = {"help": median_ms([b, "--help"]), "info": median_ms([b, "info", bvh]), "libs": libs(b)}
    helpers = [h for h in ("segue-render", "segue-view", "segue-mpi") if os.access(os.path.join(os.path.dirname(b), h), os.X_OK)]
    print(f"{b}: --help {res[b]['help']:.2f} ms, info {res[b]['info']:.2f} ms, {res[b]['libs']} shared objects"
          + "".join(f"; {h} {libs(os.path.join(os.path.dirname(b), h))}" for h in helpers))
if len(bins) == 2:
    n, o = res[bins[0]], res[bins[1]]
    print(f"new/old: --help {n['help'] / o['help']:.2f}x, info {n['info'] / o['info']:.2f}x, shared objects {n['libs']} vs {o['libs']}")
PY
