#!/bin/bash
# A .glb from segue opens in Blender (headless) with one armature of the right bone count and an
# action spanning the clip (Blender keys at its scene rate, 24 fps: duration x 24 frames).
# Usage: glb_blender.sh SEGUE BLENDER
set -euo pipefail
segue=$1
blender=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$segue" sample "$work/clips" >/dev/null
"$segue" export "$work/clips/walk.bvh" --to "$work/walk.glb" >/dev/null
cat >"$work/check.py" <<'PY'
import bpy, sys
import numpy
# Blender 3.4's glTF importer uses numpy.bool (meshes with skins), which NumPy 1.24 removed.
if not hasattr(numpy, "bool"): numpy.bool = bool
path, bones, seconds = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
arms = [o for o in bpy.data.objects if o.type == 'ARMATURE']
assert len(arms) == 1, f"{len(arms)} armatures"
assert len(arms[0].data.bones) == int(bones), f"{len(arms[0].data.bones)} bones, expected {bones}"
acts = list(bpy.data.actions)
assert len(acts) == 1, f"{len(acts)} actions"
lo, hi = acts[0].frame_range
want = float(seconds) * bpy.context.scene.render.fps
assert abs(lo) < 1e-3 and abs(hi - want) < 0.05, f"frame range {lo}..{hi}, expected 0..{want}"
print(f"blender: 1 armature, {bones} bones, action 0..{hi:.2f} at {bpy.context.scene.render.fps} fps")
PY
joints=$("$segue" info "$work/clips/walk.bvh" | awk '/joints/ {print $2; exit}')
frames=$("$segue" info "$work/clips/walk.bvh" | awk '/^  frames/ {print $2; exit}')
seconds=$(python3 -c "print(($frames - 1) / 30)")
"$blender" -b --python-exit-code 1 --python "$work/check.py" -- "$work/walk.glb" "$joints" "$seconds" 2>&1 | grep -E "^blender:|Error|assert" 
