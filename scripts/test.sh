#!/usr/bin/env bash
# Every test: set up (install, fetch data, build), then ctest. Render and GUI tests start
# their own Xvfb.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${NEUROGLOW_BUILD:-$root/build}
"$root/scripts/setup.sh"
cd "$build"
ctest --output-on-failure -j2 "$@"
