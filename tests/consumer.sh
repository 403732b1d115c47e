#!/usr/bin/env bash
# A downstream C++ project against an installed segue: `cmake --install BUILD --prefix P`, then
# tests/consumer configured with CMAKE_PREFIX_PATH=P (find_package(segue)), built and run; and the
# installed `segue` finds its helpers and its skeleton definitions with the source tree out of reach.
set -euo pipefail
build=${1:?usage: consumer.sh BUILD_DIR CONSUMER_SOURCE CMAKE}
src=$2
cmake=${3:-cmake}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log"
echo "installed: $(cd "$work/prefix" && find . -type f | wc -l) files"
"$cmake" -S "$src" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
"$cmake" --build "$work/consumer" -j 2 >"$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/consumer/segue_consumer" "$work/out"
# The installed program: its version, and the installed skeleton definitions. (Without
# SEGUE_DATA_DIR a binary uses the source tree's data/ while that exists, then share/segue.)
"$work/prefix/bin/segue" --version
SEGUE_DATA_DIR="$work/prefix/share/segue" "$work/prefix/bin/segue" map "$work/out/walk.bvh" --to humanoid | head -n 1
if [ -x "$work/prefix/libexec/segue/segue-render" ]; then
  "$work/prefix/bin/segue" render "$work/out/walk.bvh" --out "$work/out/walk.png" --frames 10 --size 160x90 >/dev/null
  test -s "$work/out/walk.png" && echo "installed segue render -> libexec/segue/segue-render: ok"
fi
echo "ok"
