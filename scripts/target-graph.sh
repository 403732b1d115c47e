#!/usr/bin/env bash
# Draws the library targets and what they link (docs/images/targets.svg) from CMake's own view of
# the build: cmake --graphviz, then graphviz's dot (Debian: graphviz; not needed to build or test).
#   scripts/target-graph.sh [OUT.svg]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/docs/images/targets.svg}
command -v dot >/dev/null || { echo "target-graph: needs graphviz's dot (apt-get install graphviz)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/CMakeGraphVizOptions.cmake" <<'CM'
set(GRAPHVIZ_GRAPH_NAME "segue")
set(GRAPHVIZ_GENERATE_PER_TARGET FALSE)
set(GRAPHVIZ_GENERATE_DEPENDERS FALSE)
set(GRAPHVIZ_EXTERNAL_LIBS TRUE)
set(GRAPHVIZ_INTERFACE_LIBS FALSE)
set(GRAPHVIZ_IGNORE_TARGETS "segue_tests;segue_header_check;segue_bench_.*;fuzz_.*;GTest::.*;benchmark::.*;assimp::.*;Threads::Threads;segue::segue;segue_consumer.*")
CM
(cd "$work" && cmake -S "$root" -B "$work" -DSEGUE_TESTS=OFF -DSEGUE_BENCHMARKS=OFF --graphviz="$work/segue.dot" >/dev/null)
# Without the legend cluster CMake adds (it takes a third of the picture).
python3 - "$work/segue.dot" <<'PY'
import re, sys
s = open(sys.argv[1]).read()
s = re.sub(r"subgraph clusterLegend \{.*?\n\}\n", "", s, flags=re.S)
open(sys.argv[1], "w").write(s)
PY
dot -Tsvg -Grankdir=BT -Gfontname=Helvetica -Nfontname=Helvetica "$work/segue.dot" -o "$out"
echo "wrote $out"
