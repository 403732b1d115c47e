#!/bin/bash
# A character's looks reach what users open segue's files in: blockman (shared characters: two
# meshes, two materials, a checker texture, UVs) on the sample walk, exported as .glb and .blend,
# opened in Blender (headless) and the .glb in three.js's GLTFLoader under Node: both meshes by
# name, each material by name with its base colour, the checker image (64x64) on the body's,
# a UV layer. Exit 77 without the shared characters.
# Usage: looks_check.sh SEGUE BLENDER SHARED_DATA_DIR [NODE_MODULES_PARENT]
set -euo pipefail
segue=$1
blender=$2
shared=$3
npm_root=${4:-}
blockman="$shared/../characters/blockman"
[[ -f $blockman/blockman.glb ]] || { echo "no shared blockman: skipped"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$segue" sample "$work/clips" >/dev/null
cat >"$work/check.py" <<'PY'
import bpy, sys
import numpy
if not hasattr(numpy, "bool"): numpy.bool = bool  # Blender 3.4's glTF importer on NumPy 1.24
path = sys.argv[sys.argv.index("--") + 1]
if path.endswith(".blend"):
    bpy.ops.wm.open_mainfile(filepath=path)
else:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
meshes = {o.name: o for o in bpy.data.objects if o.type == 'MESH'}
assert sorted(meshes) == ["body", "head"], f"mesh objects {sorted(meshes)}"
def bsdf(o):
    m = o.active_material
    assert m is not None and m.use_nodes, f"{o.name}: no node material"
    return m, next(n for n in m.node_tree.nodes if n.type == 'BSDF_PRINCIPLED')
m, b = bsdf(meshes["body"])
assert m.name == "skin_checker", m.name
links = b.inputs['Base Color'].links
assert links and links[0].from_node.type == 'TEX_IMAGE', "the body's base colour is not an image"
img = links[0].from_node.image
assert tuple(img.size) == (64, 64), f"image {tuple(img.size)}"
assert len(meshes["body"].data.uv_layers) >= 1, "no UVs"
m, b = bsdf(meshes["head"])
assert m.name == "head_blue", m.name
c = b.inputs['Base Color'].default_value
assert abs(c[0] - 0.1) < 1e-3 and abs(c[1] - 0.3) < 1e-3 and abs(c[2] - 0.9) < 1e-3, f"head colour {tuple(c)}"
print(f"blender ({path.rsplit('.', 1)[1]}): meshes body, head; skin_checker with a 64x64 image, head_blue {tuple(round(x, 3) for x in c[:3])}; {len(meshes['body'].data.uv_layers)} UV layer")
PY
cat >"$work/check.mjs" <<'JS'
import { pathToFileURL } from 'node:url';
import fs from 'node:fs';
import path from 'node:path';
const [file, threeDir] = process.argv.slice(2);
const url = f => pathToFileURL(path.join(threeDir, f)).href;
const THREE = await import(url('build/three.module.js'));
const { GLTFLoader } = await import(url('examples/jsm/loaders/GLTFLoader.js'));
// Node has no DOM: the loader's image path gets what a browser gives it (self, navigator, and
// createImageBitmap, here reading the PNG's own header for its size).
globalThis.self ??= globalThis;
if (typeof navigator === 'undefined') globalThis.navigator = { userAgent: 'node' };
globalThis.createImageBitmap = async blob => {
  const b = Buffer.from(await blob.arrayBuffer());
  return { width: b.readUInt32BE(16), height: b.readUInt32BE(20), close() {} };
};
const warn = console.warn; console.warn = () => {};
const data = fs.readFileSync(file);
const buf = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
const gltf = await new Promise((ok, bad) => new GLTFLoader().parse(buf, '', ok, bad));
console.warn = warn;
const fail = m => { console.log(`three.js: ${m}`); process.exit(1); };
const skinned = {};
gltf.scene.traverse(o => { if (o.isSkinnedMesh) skinned[o.name] = o; });
const names = Object.keys(skinned).sort();
if (names.join() !== 'body,head') fail(`skinned meshes ${names}`);
if (skinned.body.material.name !== 'skin_checker') fail(`body material ${skinned.body.material.name}`);
if (!skinned.body.geometry.attributes.uv) fail('the body has no UVs');
const head = skinned.head.material;
if (head.name !== 'head_blue') fail(`head material ${head.name}`);
const c = head.color;  // three.js keeps glTF's linear factors
const map = skinned.body.material.map;
if (!map || !map.image || map.image.width !== 64 || map.image.height !== 64) fail(`the body's map is ${map ? map.image?.width + 'x' + map.image?.height : 'missing'}`);
const json = gltf.parser.json;
const bodyMat = json.materials.find(m => m.name === 'skin_checker');
const tex = bodyMat.pbrMetallicRoughness.baseColorTexture;
if (!tex || json.images[json.textures[tex.index].source].mimeType !== 'image/png') fail('the body material has no PNG base colour texture');
console.log(`three.js: skinned meshes body, head; skin_checker with a ${map.image.width}x${map.image.height} map, head_blue ${[c.r, c.g, c.b].map(x => x.toFixed(3))}`);
JS
three=""
for d in "$npm_root" "$(pwd)"; do
  [[ -n $d && -f $d/node_modules/three/package.json ]] && { three=$d/node_modules/three; break; }
done
"$segue" export "$work/clips/walk.bvh" --character "$blockman/blockman.glb" --to "$work/out.glb" >/dev/null
"$segue" export "$work/clips/walk.bvh" --character "$blockman/blockman.fbx" --to "$work/out.blend" --blender "$blender" >/dev/null
for f in out.glb out.blend; do
  "$blender" -b --python-exit-code 1 --python "$work/check.py" -- "$work/$f" 2>&1 | grep -E "^blender|Error|assert"
done
if [[ -n $three ]]; then
  node "$work/check.mjs" "$work/out.glb" "$three"
else
  echo "three.js: skipped (npm package three not installed)"
fi
