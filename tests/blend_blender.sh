#!/bin/bash
# A .blend written by segue (export and synth) opens in Blender (headless) with one armature of the
# right bone count, an action over frames 1..N at the clip's rate, and the body (the mannequin)
# bound to the armature.
# Usage: blend_blender.sh SEGUE BLENDER
set -euo pipefail
segue=$1
blender=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$segue" sample "$work/clips" >/dev/null
"$segue" export "$work/clips/walk.bvh" --to "$work/walk.blend" --blender "$blender" >/dev/null
"$segue" build "$work/db.sqlite" "$work/clips" >/dev/null 2>&1
"$segue" synth "$work/db.sqlite" --seconds 4 --out "$work/synth.blend" --blender "$blender" >/dev/null
"$segue" synth "$work/db.sqlite" --seconds 4 --out "$work/synth.bvh" >/dev/null
cat >"$work/check.py" <<'PY'
import bpy, sys
path, bones, frames, fps = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.open_mainfile(filepath=path)
arms = [o for o in bpy.data.objects if o.type == 'ARMATURE']
assert len(arms) == 1, f"{len(arms)} armatures"
assert len(arms[0].data.bones) == int(bones), f"{len(arms[0].data.bones)} bones, expected {bones}"
acts = list(bpy.data.actions)
assert len(acts) == 1, f"{len(acts)} actions"
lo, hi = acts[0].frame_range
assert abs(lo - 1) < 1e-3 and abs(hi - int(frames)) < 1e-3, f"frame range {lo}..{hi}, expected 1..{frames}"
scene = bpy.context.scene
rate = scene.render.fps / scene.render.fps_base
assert abs(rate - float(fps)) < 1e-3, f"scene rate {rate}, expected {fps}"
meshes = [o for o in bpy.data.objects if o.type == 'MESH']
assert len(meshes) == 1, f"{len(meshes)} meshes (the body)"
mods = [m for m in meshes[0].modifiers if m.type == 'ARMATURE' and m.object == arms[0]]
assert mods, "the body is not bound to the armature"
print(f"blender: {path.split('/')[-1]}: 1 armature, {bones} bones, action 1..{hi:.0f} at {rate:.3g} fps, body of {len(meshes[0].data.vertices)} vertices bound to it")
PY
for name in walk synth; do
  bvh="$work/clips/walk.bvh"
  [ "$name" = synth ] && bvh="$work/synth.bvh"
  joints=$("$segue" info "$bvh" | awk '/joints/ {print $2; exit}')
  frames=$("$segue" info "$bvh" | awk '/^  frames/ {print $2; exit}')
  "$blender" -b --python-exit-code 1 --python "$work/check.py" -- "$work/$name.blend" "$joints" "$frames" 30 2>&1 | grep -E "^blender:|Error|assert"
done
