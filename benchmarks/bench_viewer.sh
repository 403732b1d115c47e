#!/bin/bash
# Frame time of the interactive viewer (ImGui panels and all) at 1280x720 under Xvfb and Mesa's
# llvmpipe, with 1 and with 10 characters playing (target: 60 frames/s with 10), and with four
# skinned Genos (the shared character, when present; target: 60 frames/s).
# Usage: benchmarks/bench_viewer.sh [build/release/segue] [Geno.fbx]
set -euo pipefail
segue=${1:-build/release/segue}
geno=${2:-$(dirname "$0")/../../shared/data/characters/geno/Geno.fbx}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$segue" sample "$work/clips" >/dev/null
cases=("1|" "10|")
[[ -f $geno ]] && cases+=("4|$geno")
for c in "${cases[@]}"; do
  n=${c%%|*}
  character=${c#*|}
  {
    [[ -n $character ]] && echo "character $character"
    for i in $(seq 1 "$n"); do
      f=$(ls "$work"/clips/*.bvh | sed -n "$(( (i - 1) % 5 + 1 ))p")
      echo "open $f"
    done
    echo "camera fixed"
    echo "camera frame"
    echo "play"
    echo "wait 300"
    echo "quit"
  } >"$work/script.txt"
  echo -n "$n character(s)${character:+ on $(basename "$character")}: "
  xvfb-run -a -s "-screen 0 1280x720x24" "$segue" view --script "$work/script.txt" --stats --size 1280x720 | grep "frames at"
done
