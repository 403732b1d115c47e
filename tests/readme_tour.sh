#!/usr/bin/env bash
# Runs README.md's short tour exactly as written (the lines between <!-- tour --> and
# <!-- /tour -->), with `segue` meaning the built program, in a scratch folder.
set -euo pipefail
segue=$(realpath "${1:?usage: readme_tour.sh SEGUE README}")
readme=$(realpath "${2:?}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/bin"
ln -s "$segue" "$work/bin/segue"
for h in segue-render segue-view segue-mpi; do [ -x "$(dirname "$segue")/$h" ] && ln -s "$(dirname "$segue")/$h" "$work/bin/$h"; done
lines=$(awk '/<!-- tour -->/{on=1; next} /<!-- \/tour -->/{on=0} on && /^segue /' "$readme")
[ -n "$lines" ] || { echo "FAIL: no tour in $readme"; exit 1; }
cd "$work"
n=0
while IFS= read -r line; do
  cmd=${line%%#*}
  if [[ $cmd == "segue render"* ]] && ! "$work/bin/segue" render --help >/dev/null 2>&1; then echo "skipped (no segue-render): $cmd"; continue; fi
  echo "+ $cmd"
  PATH="$work/bin:$PATH" bash -c "$cmd" >"$work/out.log" 2>&1 || { cat "$work/out.log"; echo "FAIL: $cmd"; exit 1; }
  n=$((n + 1))
done <<<"$lines"
ls -la "$work" | sed 's/^/  /'
test -s walk.bvh && test -s walk.glb && test -s motion.db
echo "ok: $n tour commands ran"
