#!/usr/bin/env bash
# The layer check fails on a deliberately wrong include: a copy of the tree where math includes
# synth (and the GL header appears in the graph layer) must be refused, naming both lines.
set -euo pipefail
root=${1:?usage: layers_forbidden.sh REPO_ROOT}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/docs" "$work/tests"
cp -r "$root/include" "$root/src" "$root/apps" "$work/"
cp "$root/docs/architecture.md" "$work/docs/"
python3 "$root/tests/check_layers.py" "$work" >/dev/null  # the copy passes as it is
echo '#include "segue/synth/synthesizer.h"' >>"$work/src/math/quat.cpp"
echo '#include <GL/gl.h>' >>"$work/src/graph/distance.cpp"
if out=$(python3 "$root/tests/check_layers.py" "$work"); then
  echo "FAIL: the check accepted a forbidden include"; exit 1
fi
echo "$out"
grep -q "src/math/quat.cpp:.*math may not include segue/synth/synthesizer.h" <<<"$out"
grep -q "src/graph/distance.cpp:.*<GL/gl.h> is used only by" <<<"$out"
echo "ok: both forbidden includes were named"
