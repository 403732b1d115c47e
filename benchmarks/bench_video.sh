#!/bin/bash
# A video with a character against the mannequin's: `segue render` of one clip to a 640x360 MP4
# with the mannequin and with a skinned character (Geno, the shared character, with its reading
# and retargeting), wall time of the whole command, best of 3, and the ratio (target: at most 1.5).
# Usage: benchmarks/bench_video.sh [build/release/segue] [CLIP] [CHARACTER]
set -euo pipefail
segue=${1:-build/release/segue}
shared=$(dirname "$0")/../../shared/data
clip=${2:-$shared/mocap/bandai-namco/dataset-2_walk_normal_001.bvh}
character=${3:-$shared/characters/geno/Geno.fbx}
[[ -f $clip && -f $character ]] || { echo "bench_video: needs $clip and $character"; exit 0; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
best() {
  local b=1e9
  for _ in 1 2 3; do
    local t0 t1
    t0=$(date +%s.%N)
    "$segue" render "$clip" -o "$work/v.mp4" --size 640x360 "$@" >/dev/null 2>&1
    t1=$(date +%s.%N)
    b=$(python3 -c "print(min($b, $t1 - $t0))")
  done
  echo "$b"
}
frames=$("$segue" info "$clip" | awk '/^  frames/ {print $2}')
m=$(best)
c=$(best --character "$character")
python3 -c "
m, c, n = $m, $c, $frames
print(f'video of {n} frames at 640x360: mannequin {m:.2f} s ({n / m:.0f} frames/s), $(basename "$character") {c:.2f} s ({n / c:.0f} frames/s): {c / m:.2f}x (target at most 1.5x)')"
