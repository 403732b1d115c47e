#!/usr/bin/env bash
# The add-on's panel, as docs/blender.md shows it: Blender with its window (under Xvfb), the
# sample walk's armature following a curve drawn in the scene, the segue panel in the sidebar.
#   scripts/blender-panel-screenshot.sh BUILD_DIR OUT.png
set -euo pipefail
build=$(cd "$1" && pwd)
out=$(realpath -m "$2")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/segue" sample "$work/motions" >/dev/null
export BLENDER_USER_CONFIG=$work/config BLENDER_USER_SCRIPTS=$work/scripts
# Preferences first (no splash; the add-on installed from its zip, enabled, pointed at the module).
blender -b --factory-startup --python-exit-code 1 --python "$here/blender_panel_screenshot.py" -- prefs "$build/segue_motion.zip" "$build/python" >/dev/null
xvfb-run -a -s "-screen 0 1300x1250x24" blender --python "$here/blender_panel_screenshot.py" -- shot "$work/motions" "$work/motion.sqlite" "$out" >/dev/null 2>&1
test -s "$out" && echo "wrote $out"
