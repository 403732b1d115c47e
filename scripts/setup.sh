#!/usr/bin/env bash
# Installs everything segue needs on a fresh Debian 12 (bookworm) machine. Idempotent: a second run
# installs nothing new. Runs as root, or through sudo when not root.
#   scripts/setup.sh            Debian packages + npm packages (three.js for conformance checks)
#   SEGUE_SETUP_MINIMAL=1 ...   only what building and testing the library needs (no Blender/GL)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi

pkgs=(
  # build
  build-essential cmake pkg-config ninja-build git clang libclang-rt-14-dev
  # style: the formatting check (clang-format 14, the version .clang-format is checked with)
  clang-format
  # core library
  libsqlite3-dev libcli11-dev nlohmann-json3-dev libtinygltf-dev libstb-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev libassimp-dev python3
  # viewer and headless rendering: GL through glvnd (libOpenGL + libEGL; libgl-dev for the GL
  # headers), Mesa's software drivers, Xvfb for the scripted viewer test, ffmpeg for video
  libimgui-dev libglfw3-dev libopengl-dev libegl-dev libgl-dev libgl1-mesa-dri libegl-mesa0
  xvfb xauth ffmpeg
  # conformance and export (Blender's glTF add-on needs numpy); headless Chromium for the HTML catalog test
  blender python3-numpy chromium
  # distributed database builds
  libopenmpi-dev openmpi-bin
  # the Python module (import segue) and its tests
  pybind11-dev python3-dev python3-numpy python3-pytest
  # docs/python.md's plots (its examples run as a test)
  python3-matplotlib
)
if [ "${SEGUE_SETUP_MINIMAL:-0}" = 1 ]; then
  pkgs=(build-essential cmake pkg-config ninja-build clang libclang-rt-14-dev clang-format libsqlite3-dev
        libcli11-dev nlohmann-json3-dev libtinygltf-dev libstb-dev libgtest-dev libgmock-dev libbenchmark-dev libassimp-dev)
fi

# Node.js and npm: the machine's own when present (a nodesource nodejs bundles npm and conflicts
# with Debian's npm package); Debian's otherwise.
if ! command -v npm >/dev/null && [ "${SEGUE_SETUP_MINIMAL:-0}" != 1 ]; then pkgs+=(nodejs npm); fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

# three.js's BVHLoader, for the conformance checks (package.json pins the version)
if command -v npm >/dev/null && [ "${SEGUE_SETUP_MINIMAL:-0}" != 1 ]; then
  if [ ! -f "$here/node_modules/three/package.json" ]; then
    (cd "$here" && npm install --no-audit --no-fund --loglevel=error)
  else
    echo "setup: npm packages present"
  fi
fi
