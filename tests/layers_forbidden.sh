#!/usr/bin/env bash
# The layer check fails on deliberately wrong includes: a copy of the tree where math includes
# synth, the GL header appears in the graph layer, Assimp in the clip layer, nlohmann's JSON in
# skeleton, and GLFW in a viewer file other than the one that opens the window must be refused,
# naming every line.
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
echo '#include <assimp/scene.h>' >>"$work/src/clip/fk.cpp"
echo '#include <nlohmann/json.hpp>' >>"$work/src/skeleton/skeleton.cpp"
echo '#include <GLFW/glfw3.h>' >>"$work/apps/viewer/panels.cpp"
if out=$(python3 "$root/tests/check_layers.py" "$work"); then
  echo "FAIL: the check accepted a forbidden include"; exit 1
fi
echo "$out"
grep -q "src/math/quat.cpp:.*math may not include segue/synth/synthesizer.h" <<<"$out"
grep -q "src/graph/distance.cpp:.*<GL/gl.h> is used only by" <<<"$out"
grep -q "src/clip/fk.cpp:.*<assimp/scene.h> is used only by io" <<<"$out"
grep -q "src/skeleton/skeleton.cpp:.*<nlohmann/json.hpp> is used only by" <<<"$out"
grep -q "apps/viewer/panels.cpp:.*<GLFW/glfw3.h> is used only by apps/viewer/viewer.cpp" <<<"$out"
echo "ok: every forbidden include was named"
