#!/bin/bash
# Frame time of the interactive viewer (ImGui panels and all) at 1280x720 under Xvfb and Mesa's
# llvmpipe, with 1 and with 10 characters playing (target: 60 frames/s with 10).
# Usage: benchmarks/bench_viewer.sh [build/release/segue]
set -euo pipefail
segue=${1:-build/release/segue}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$segue" sample "$work/clips" >/dev/null
for n in 1 10; do
  {
    for i in $(seq 1 "$n"); do
      f=$(ls "$work"/clips/*.bvh | sed -n "$(( (i - 1) % 5 + 1 ))p")
      echo "open $f"
    done
    echo "camera fixed"
    echo "camera frame"
    echo "play"
    echo "wait 300"
    echo "quit"
  } >"$work/script$n.txt"
  xvfb-run -a -s "-screen 0 1280x720x24" "$segue" view --script "$work/script$n.txt" --stats --size 1280x720 | grep "frames at"
done
