#!/usr/bin/env bash
# Builds the Debian package: a build of its own (installed layout under /usr, presets from
# /usr/share/neuroglow, no tests), then cpack -G DEB. Prints the .deb's path last.
# Usage: scripts/package.sh [BUILD_DIR]   (default: build-package, beside build/)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-package}
# ccache (installed by scripts/setup.sh), keyed on paths relative to the source tree: in a
# folder as deep as the main build's, most objects are the main build's, compiled once.
launcher=$(command -v ccache >/dev/null && echo ccache || true)
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
cmake -S "$root" -B "$build" -DCMAKE_INSTALL_PREFIX=/usr -DNEUROGLOW_PACKAGE=ON -DNEUROGLOW_BUILD_TESTING=OFF \
  -DCMAKE_CXX_COMPILER_LAUNCHER="$launcher" -DCMAKE_C_COMPILER_LAUNCHER="$launcher" >/dev/null
cmake --build "$build" -j2 >/dev/null
(cd "$build" && cpack -G DEB >/dev/null)
ls -t "$build"/neuroglow_*.deb | head -n 1
