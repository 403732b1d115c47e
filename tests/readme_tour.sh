#!/usr/bin/env bash
# Runs a document's command block exactly as written (the lines between <!-- MARKER --> and
# <!-- /MARKER -->; MARKER defaults to "tour", README.md's short tour; docs/cli.md's "examples"
# runs every command), with `segue` meaning the built program, in a scratch folder.
set -euo pipefail
segue=$(realpath "${1:?usage: readme_tour.sh SEGUE FILE [MARKER]}")
readme=$(realpath "${2:?}")
marker=${3:-tour}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/bin"
ln -s "$segue" "$work/bin/segue"
for h in segue-render segue-view segue-mpi; do [ -x "$(dirname "$segue")/$h" ] && ln -s "$(dirname "$segue")/$h" "$work/bin/$h"; done
lines=$(awk -v m="$marker" '$0 == "<!-- " m " -->" {on=1; next} $0 == "<!-- /" m " -->" {on=0} on && !/^```/ && NF' "$readme")
[ -n "$lines" ] || { echo "FAIL: no '$marker' block in $readme"; exit 1; }
cd "$work"
n=0
while IFS= read -r line; do
  cmd=${line%%#*}
  if [[ $cmd == "segue render"* ]] && ! "$work/bin/segue" render --help >/dev/null 2>&1; then echo "skipped (no segue-render): $cmd"; continue; fi
  if [[ $cmd == "segue view"* ]] && ! "$work/bin/segue" view --help >/dev/null 2>&1; then echo "skipped (no segue-view): $cmd"; continue; fi
  echo "+ $cmd"
  PATH="$work/bin:$PATH" bash -c "$cmd" >"$work/out.log" 2>&1 || { cat "$work/out.log"; echo "FAIL: $cmd"; exit 1; }
  n=$((n + 1))
done <<<"$lines"
ls -la "$work" | sed 's/^/  /'
test -s motion.db
[ "$marker" != tour ] || { test -s walk.bvh && test -s walk.glb; }
echo "ok: $n $marker commands ran"
