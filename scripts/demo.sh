#!/usr/bin/env bash
# The main job on segue's own sample data: install, build (release), write the built-in sample
# motions, inspect them, and convert them (rotation order change, resampling, scaling), checking
# that the converted files read back. Output goes to out/demo/ (or $1).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out=${1:-out/demo}
SEGUE_SETUP_MINIMAL=${SEGUE_SETUP_MINIMAL:-0} bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target segue_user_programs  # segue, its helpers, the Python module, the add-on
segue=build/release/segue

mkdir -p "$out/samples" "$out/converted"
echo "== built-in sample motions"
$segue sample "$out/samples"
echo "== what they hold"
$segue info "$out/samples/walk.bvh"
$segue info --json "$out"/samples/*.bvh >"$out/samples.json"
echo "== conversions"
for f in "$out"/samples/*.bvh; do
  name=$(basename "$f" .bvh)
  $segue convert "$f" "$out/converted/${name}_xyz_60fps_m.bvh" --rotation-order XYZ --fps 60 --scale 0.01
done
$segue info "$out/converted/walk_xyz_60fps_m.bvh"
echo "== onto the canonical humanoid"
$segue map "$out/samples/walk.bvh"
$segue retarget "$out/samples/walk.bvh" "$out/converted/walk_canonical.bvh" --report
echo "== the sample library as an archive"
$segue archive index "$out/samples" --catalog "$out/archive.sqlite" --html "$out/archive"
echo "== a motion database of the samples (transitions between frames, pruned)"
$segue build "$out/motion.db" "$out/samples"
$segue graph "$out/motion.db" | head -n 12
$segue transitions "$out/motion.db" --clip walk --frame 30 | head -n 6
mkdir -p "$out/plots"
$segue plot "$out/motion.db" --kind frames --clip walk --clip run --out "$out/plots/transitions_per_frame.svg"
$segue plot "$out/motion.db" --kind jumps --clip walk --clip walk_turn_left --out "$out/plots/walk_to_turn.svg"
$segue plot "$out/motion.db" --kind joints --clip walk --joint LeftUpLeg --joint LeftLowLeg --style smooth --out "$out/plots/walk_legs.svg"
$segue plot "$out/motion.db" --kind matrix --out "$out/plots/clip_matrix.svg"
echo "== new motion from the database: a 30 s random walk"
mkdir -p "$out/synth"
$segue synth "$out/motion.db" --out "$out/synth/random_walk.bvh" --seconds 30 --seed 1 --report "$out/synth/random_walk_report.json"
$segue info "$out/synth/random_walk.bvh" | head -n 5
echo "== following a path: an S-curve 10 m long"
$segue synth "$out/motion.db" --out "$out/synth/s_curve.bvh" --mode path --path-shape s:10 --clip walk --fix-feet --report "$out/synth/s_curve_report.json"
$segue export "$out/synth/s_curve.bvh" --to "$out/synth/s_curve.glb"
echo "== steering: walk north, turn east, then run south-west (a script of requests)"
printf '# time_s direction_deg speed_m_per_s\n0 0 1.3\n4 90 1.3\n8 -135 3.0\n' > "$out/synth/steer.txt"
$segue synth "$out/motion.db" --out "$out/synth/steered.bvh" --mode steer --steer "$out/synth/steer.txt" --seconds 12 --clip walk --report "$out/synth/steered_report.json"
echo "== the same requests by motion matching (every frame searched every 0.1 s), feet locked"
$segue synth "$out/motion.db" --out "$out/synth/matched.bvh" --mode match --steer "$out/synth/steer.txt" --seconds 12 --clip walk --fix-feet --report "$out/synth/matched_report.json"
if $segue render --help >/dev/null 2>&1; then
  echo "== previews of the synthesized motion (headless rendering, no display needed)"
  $segue render "$out/synth/s_curve.bvh" --out "$out/synth/s_curve.png" --frames 150 --size 960x540 --camera fixed
  $segue render "$out/synth/random_walk.bvh" --out "$out/synth/random_walk.mp4" --frames 0:300 --size 640x360
fi
if command -v blender >/dev/null; then
  echo "== Blender scene of the random walk (Blender run headless)"
  $segue export "$out/synth/random_walk.bvh" --to "$out/synth/random_walk.blend"
fi
echo "== done: $out/samples (BVH), $out/converted (BVH), $out/samples.json, $out/archive/index.html, $out/motion.db, $out/plots/*.svg, $out/synth/"
