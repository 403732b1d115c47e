#!/bin/bash
# segue reads an FBX file as Blender does: every joint's world position on every frame, read by
# segue (segue joint-points) and by Blender's own FBX importer (headless), agree within 1e-4 of the
# body's height, after the one similarity Blender's import applies (its axis change, a rotation by
# quarter turns, and its unit scale, a power of ten; both checked, so a wrong axis or unit fails).
# Files: the Blender 3.4 FBX exports in the shared data, the Geno character (its bind pose), and
# any FBX files given after the shared folder (fbx_export_check.sh gives segue's own).
# Usage: fbx_blender_check.sh SEGUE BLENDER SHARED_DATA_DIR [FILE.fbx...]
set -euo pipefail
segue=$1
blender=$2
shared=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
files=("${@:4}")
for f in "$shared"/../exports/blender-3.4/*.fbx "$shared"/../characters/geno/Geno.fbx; do
  [[ -f $f && ${SEGUE_FBX_ONLY_GIVEN:-0} != 1 ]] && files+=("$f")
done
if ((${#files[@]} == 0)); then
  echo "no FBX files in the shared data: skipped"
  exit 77
fi
cat >"$work/check.py" <<'PY'
import bpy, sys
import numpy as np
fbx, ours = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.fbx(filepath=fbx)
arms = [o for o in bpy.context.scene.objects if o.type == 'ARMATURE']
assert len(arms) == 1, f"{len(arms)} armatures"
arm = arms[0]
# segue's positions: FRAME NAME x y z
seg = {}
for line in open(ours):
    f, name, x, y, z = line.split()
    seg.setdefault(int(f), {})[name] = (float(x), float(y), float(z))
frames = sorted(seg)
scene = bpy.context.scene
act = arm.animation_data.action if arm.animation_data else None
first = int(round(act.frame_range[0])) if act else scene.frame_current
names = [b.name for b in arm.pose.bones if b.name in seg[0]]
# Every joint segue read is a bone in Blender, but for the root node Blender may fold into the armature
# object (Blender also keeps bones for helper and end nodes that carry no skin, which segue drops).
assert len(names) >= len(seg[0]) - 1, f"only {len(names)} of segue's {len(seg[0])} joints are bones in Blender"
A, B = [], []
# segue's frames fall on the file's keys, so Blender is evaluated at the densest curve's keys (a
# file Blender wrote from a BVH with "Frame Time: 0.016667" keys at 59.9988 per second, which its
# importer places between its 60 fps frames).
at = [first + f for f in frames]
if act:
    dense = max(act.fcurves, key=lambda c: len(c.keyframe_points))
    keys = [k.co.x for k in dense.keyframe_points]
    if len(keys) == len(frames):
        at = keys
for f, x in zip(frames, at):
    scene.frame_set(int(np.floor(x)), subframe=float(x - np.floor(x)))
    m = arm.matrix_world
    # No animation: segue's one frame is the bind pose, Blender's rest (its pose is the nodes' own
    # transforms, which a file may leave elsewhere).
    B.append([tuple(m @ (arm.pose.bones[n].head if act else arm.data.bones[n].head_local)) for n in names])
    A.append([seg[f][n] for n in names])
A, B = np.array(A), np.array(B)
# The similarity B ~ s R A + t, fitted on the first frames (Umeyama).
a, b = A[:50].reshape(-1, 3), B[:50].reshape(-1, 3)
ma, mb = a.mean(0), b.mean(0)
U, S, Vt = np.linalg.svd((a - ma).T @ (b - mb))
D = np.eye(3)
D[2, 2] = np.sign(np.linalg.det(U @ Vt))
R = (U @ D @ Vt).T
s = (S * np.diag(D)).sum() / ((a - ma) ** 2).sum()
t = mb - s * (ma @ R.T)
assert np.abs(np.abs(R) - np.round(np.abs(R))).max() < 1e-4, f"the fitted rotation is not an axis change:\n{R}"
assert abs(np.log10(s) - round(np.log10(s))) < 1e-4, f"the fitted scale {s} is not a power of ten"
height = np.ptp(A.reshape(-1, 3), axis=0).max()
err = np.linalg.norm(s * (A @ R.T) + t - B, axis=2) / (s * height)
f, j = np.unravel_index(err.argmax(), err.shape)
print(f"{fbx.split('/')[-1]}: {len(names)} joints x {len(frames)} frames, scale {s:g}: largest difference "
      f"{err.max():.2g} of the height (frame {frames[f]}, {names[j]}), mean {err.mean():.2g}")
assert err.max() < 1e-4, "segue and Blender read this FBX differently"
PY
status=0
for f in "${files[@]}"; do
  "$segue" joint-points "$f" "$work/points.txt"
  if ! "$blender" -b --factory-startup --python-exit-code 1 --python "$work/check.py" -- "$f" "$work/points.txt" >"$work/log" 2>&1; then
    tail -n 20 "$work/log"
    status=1
  else
    grep -E "largest difference" "$work/log"
  fi
done
exit $status
