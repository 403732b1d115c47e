#!/bin/bash
# segue's FBX output (.fbx from export and synth) reads back as what was written: by Assimp (segue's
# own FBX reader: every joint on every frame against the BVH it came from, within 1e-4 of the body's
# height) and by Blender's FBX importer (fbx_blender_check.sh: Blender and segue agree on it). The
# sample walk with the mannequin, a synthesized walk on the sample rig, and the walk on Geno (its
# meshes and textures) when the shared data is there.
# Usage: fbx_export_check.sh SEGUE BLENDER SHARED_DATA_DIR
set -euo pipefail
segue=$1
blender=$2
shared=$3
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$segue" sample "$work/s" >/dev/null
"$segue" export "$work/s/walk.bvh" --to "$work/walk.fbx" --blender "$blender"
"$segue" build "$work/db.sqlite" "$work/s" >/dev/null
"$segue" synth "$work/db.sqlite" -o "$work/synth.fbx" --seconds 4 --blender "$blender" >/dev/null
"$segue" synth "$work/db.sqlite" -o "$work/synth.bvh" --seconds 4 >/dev/null
files=("$work/walk.fbx" "$work/synth.fbx")
geno="$shared/../characters/geno/Geno.fbx"
if [[ -f $geno ]]; then
  "$segue" export "$work/s/walk.bvh" --to "$work/walk_geno.fbx" --character "$geno" --blender "$blender"
  "$segue" info "$work/walk_geno.fbx" | grep -q "Geno .*UVs" || { echo "walk_geno.fbx lost Geno's mesh or UVs"; exit 1; }
  files+=("$work/walk_geno.fbx")
fi
# Read back by Assimp against the motion written.
for pair in "walk.bvh:s/walk.bvh" "synth.fbx:synth.bvh"; do
  out=${pair%%:*}; src=${pair#*:}
  [[ $out == walk.bvh ]] && out=walk.fbx
  "$segue" joint-points "$work/$out" "$work/a.txt"
  "$segue" joint-points "$work/$src" "$work/b.txt"
  /usr/bin/python3 - "$work/a.txt" "$work/b.txt" "$out" <<'PY'
import sys
import numpy as np
def read(p):
    d = {}
    for line in open(p):
        f, n, x, y, z = line.split()
        d[(int(f), n)] = (float(x), float(y), float(z))
    return d
a, b = read(sys.argv[1]), read(sys.argv[2])
assert set(a) == set(b), f"{sys.argv[3]}: joints or frames differ ({len(a)} against {len(b)})"
A = np.array([a[k] for k in sorted(b)]); B = np.array([b[k] for k in sorted(b)])
height = np.ptp(B, axis=0).max()
err = np.linalg.norm(A - B, axis=1).max() / height
print(f"{sys.argv[3]} read back by Assimp: {len(b)} joint-frames, largest difference {err:.2g} of the height")
assert err < 1e-4, "the FBX does not hold the motion written"
PY
done
# Read by Blender as segue reads it (the same similarity check as the shared FBX files).
SEGUE_FBX_ONLY_GIVEN=1 "$here/fbx_blender_check.sh" "$segue" "$blender" "$shared" "${files[@]}"
