#!/usr/bin/env bash
# The core `segue` program loads no GL, EGL, GLFW, X11 or MPI library at start: those belong to
# the helper programs (apps/cli/helpers.h). Prints what it loads.
set -euo pipefail
segue=${1:?usage: startup_libraries.sh SEGUE}
libs=$(LD_TRACE_LOADED_OBJECTS=1 "$segue" | awk '{print $1}')
echo "$segue loads $(wc -l <<<"$libs") shared objects:" $libs
if bad=$(grep -E 'lib(GL|EGL|OpenGL|GLX|glfw|X11|xcb|mpi|open-pal|open-rte|hwloc|gbm|drm|LLVM)' <<<"$libs"); then
  echo "FAIL: the core program loads" $bad; exit 1
fi
echo "ok"
