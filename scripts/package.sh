#!/usr/bin/env bash
# Builds the Debian package: a build of its own (installed layout under /usr, presets from
# /usr/share/neuroglow, no tests), then cpack -G DEB. Prints the .deb's path last.
# Usage: scripts/package.sh [BUILD_DIR]   (default: build/package)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/package}
cmake -S "$root" -B "$build" -DCMAKE_INSTALL_PREFIX=/usr -DNEUROGLOW_PACKAGE=ON -DNEUROGLOW_BUILD_TESTING=OFF >/dev/null
cmake --build "$build" -j2 >/dev/null
(cd "$build" && cpack -G DEB >/dev/null)
ls -t "$build"/neuroglow_*.deb | head -n 1
