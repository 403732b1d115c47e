#!/bin/bash
# A .glb with a body (the mannequin on the sample walk; Geno with a retargeted Bandai walk when the
# shared data is there) opens in Blender (headless) and in three.js's GLTFLoader under Node: one
# skinned mesh, its vertex count, the skin's joint count, the animation's length; and Blender's
# evaluated vertex positions at three frames equal segue's own skinning (segue skin-points)
# within 1e-3 of the character's height.
# Usage: glb_skin_check.sh SEGUE BLENDER SHARED_DATA_DIR [NODE_MODULES_PARENT]
set -euo pipefail
segue=$1
blender=$2
shared=$3
npm_root=${4:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$segue" sample "$work/clips" >/dev/null
cases=("$work/clips/walk.bvh|")
geno="$shared/../characters/geno/Geno.fbx"
walk="$shared/bandai-namco/dataset-2_walk_normal_001.bvh"
if [[ -f $geno && -f $walk ]]; then cases+=("$walk|$geno"); fi
blockman="$shared/../characters/blockman/blockman.glb"  # two meshes, two materials
if [[ -f $blockman && -f $walk ]]; then cases+=("$walk|$blockman"); fi
cat >"$work/check.py" <<'PY'
import bpy, sys, mathutils
import numpy
# Blender 3.4's glTF importer uses numpy.bool, which NumPy 1.24 (Debian 12) removed: give it back.
if not hasattr(numpy, "bool"): numpy.bool = bool
from mathutils import kdtree
path, points, joints, seconds = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
scene = bpy.context.scene
arms = [o for o in bpy.data.objects if o.type == 'ARMATURE']
meshes = [o for o in bpy.data.objects if o.type == 'MESH']
assert len(arms) == 1 and len(meshes) >= 1, f"{len(arms)} armatures, {len(meshes)} meshes"
assert len(arms[0].data.bones) == int(joints), f"{len(arms[0].data.bones)} bones, expected {joints}"
lo, hi = bpy.data.actions[0].frame_range
want = float(seconds) * scene.render.fps
assert abs(hi - want) < 0.05, f"action ends at {hi}, expected {want}"
ours = {}
for line in open(points):
    f, x, y, z = line.split()
    ours.setdefault(int(f), []).append(mathutils.Vector((float(x), float(y), float(z))))
worst, height = 0.0, 0.0
for frame, pts in sorted(ours.items()):
    scene.frame_set(round(frame / 30 * scene.render.fps))  # segue frames at 30 fps
    dg = bpy.context.evaluated_depsgraph_get()
    verts = []
    for mesh in meshes:  # every body mesh, together (segue's points are all of them)
        ev = mesh.evaluated_get(dg)
        m = ev.to_mesh()
        verts += [mesh.matrix_world @ v.co for v in m.vertices]
        ev.to_mesh_clear()
    # Blender is Z up: glTF (x, y, z) is Blender (x, -z, y).
    verts = [mathutils.Vector((v.x, v.z, -v.y)) for v in verts]
    assert len(verts) == len(pts), f"frame {frame}: {len(verts)} vertices in Blender, {len(pts)} in segue"
    tree = kdtree.KDTree(len(verts))
    for i, v in enumerate(verts): tree.insert(v, i)
    tree.balance()
    ys = [p.y for p in pts]
    height = max(height, max(ys) - min(ys))
    for p in pts:
        worst = max(worst, tree.find(p)[2])
print(f"blender: {len(meshes)} skinned mesh(es), {len(verts)} vertices, {joints} bones, action 0..{hi:.1f}; "
      f"largest vertex difference from segue's skinning {worst / height:.2g} of the height")
assert worst < 1e-3 * height, f"vertices differ by {worst} m (height {height} m)"
PY
cat >"$work/check.mjs" <<'JS'
import { pathToFileURL } from 'node:url';
import fs from 'node:fs';
import path from 'node:path';
const [file, vertices, joints, seconds, threeDir] = process.argv.slice(2);
const url = f => pathToFileURL(path.join(threeDir, f)).href;
const THREE = await import(url('build/three.module.js'));
const { GLTFLoader } = await import(url('examples/jsm/loaders/GLTFLoader.js'));
// Node has no DOM: textures get what a browser gives the loader (looks_check.sh checks them).
globalThis.self ??= globalThis;
if (typeof navigator === 'undefined') globalThis.navigator = { userAgent: 'node' };
globalThis.createImageBitmap = async () => ({ width: 1, height: 1, close() {} });
const data = fs.readFileSync(file);
const buf = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
const gltf = await new Promise((ok, bad) => new GLTFLoader().parse(buf, '', ok, bad));
const skinned = [];
gltf.scene.traverse(o => { if (o.isSkinnedMesh) skinned.push(o); });
const fail = m => { console.log(`three.js: ${m}`); process.exit(1); };
if (skinned.length < 1) fail('no skinned mesh');
const n = skinned.reduce((sum, m) => sum + m.geometry.attributes.position.count, 0);
if (n !== Number(vertices)) fail(`${n} vertices, expected ${vertices}`);
if (skinned[0].skeleton.bones.length !== Number(joints)) fail(`${skinned[0].skeleton.bones.length} bones, expected ${joints}`);
const d = gltf.animations[0].duration;
if (Math.abs(d - Number(seconds)) > 1e-3) fail(`animation ${d} s, expected ${seconds}`);
console.log(`three.js: ${skinned.length} skinned mesh(es), ${n} vertices, ${joints} bones, animation ${d.toFixed(3)} s`);
JS
three=""
for d in "$npm_root" "$(pwd)"; do
  [[ -n $d && -f $d/node_modules/three/package.json ]] && { three=$d/node_modules/three; break; }
done
for c in "${cases[@]}"; do
  in=${c%%|*}
  ch=${c#*|}
  args=()
  [[ -n $ch ]] && args=(--character "$ch")
  "$segue" export "$in" "${args[@]}" --to "$work/out.glb" >/dev/null
  "$segue" skin-points "$in" "$work/points.txt" --frames 0,90,180 "${args[@]}"
  joints=$("$segue" info "$work/out.glb" | awk '/joints/ {print $2; exit}')
  frames=$("$segue" info "$work/out.glb" | awk '/^  frames/ {print $2; exit}')
  seconds=$(python3 -c "print(($frames - 1) / 30)")
  vertices=$(awk '$1 == 0' "$work/points.txt" | wc -l)
  echo "$(basename "$in")${ch:+ on $(basename "$ch")}:"
  "$blender" -b --python-exit-code 1 --python "$work/check.py" -- "$work/out.glb" "$work/points.txt" "$joints" "$seconds" 2>&1 | grep -E "^blender:|Error|assert"
  if [[ -n $three ]]; then
    node "$work/check.mjs" "$work/out.glb" "$vertices" "$joints" "$seconds" "$three"
  else
    echo "three.js: skipped (npm package three not installed)"
  fi
done
