#!/usr/bin/env bash
# The main job: set up (install, fetch data, build), then show the real Colin27 T1 through
# the NeuroGlow reader as a "NeuroGlow Volume", glowing with a motor activation — in the
# ParaView window when there is a display, as a live session (a simulated run replayed at
# 4x, followed by the Real-time fMRI panel), else rendered headless (Xvfb) to a PNG of the
# simulated activation whose path is printed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${NEUROGLOW_BUILD:-$root/build}
# NEUROGLOW_SKIP_SETUP=1: the tree is set up and built already (the tests run demo.sh so: a
# test must not reconfigure or rebuild the tree it tests).
if [ "${NEUROGLOW_SKIP_SETUP:-0}" != 1 ]; then
  "$root/scripts/setup.sh"
fi

export NEUROGLOW_DATA=${NEUROGLOW_DATA:-$HOME/.cache/neuroglow/data}
plugin_dir="$build/lib/paraview-5.11/plugins/NeuroGlow"
export NEUROGLOW_PLUGIN="$plugin_dir/NeuroGlow.so" NEUROGLOW_SOURCE_DIR="$root"
export NEUROGLOW_CLI="$build/Logic/CLI/neuroglow" # simulates the motor activation that glows
scene="$root/Testing/Scripts/neuroglow_scene.py"

if [ -n "${DISPLAY:-}" ]; then
  echo "demo: opening ParaView on a live demo session (a simulated motor run replayed at 4x)"
  # NEUROGLOW_DEMO_TEST_SCRIPT=FILE (the GUI test): ParaView's Qt test player plays FILE while
  # the demo runs, then ParaView exits with its result; --dr keeps the tester's own ParaView
  # settings (and the welcome dialog) out of it.
  testing=()
  if [ -n "${NEUROGLOW_DEMO_TEST_SCRIPT:-}" ]; then
    testing=(--dr --test-script="$NEUROGLOW_DEMO_TEST_SCRIPT" --exit)
  fi
  NEUROGLOW_LIVE=1 PV_PLUGIN_PATH="$plugin_dir" exec paraview --script="$scene" "${testing[@]}"
fi
png="$build/neuroglow-demo.png"
echo "demo: no display; rendering headless"
# Xvfb of its own that does not reset between clients (xvfb-run's does, and the next client
# can then fail with "bad X server connection").
"$root/Testing/Scripts/with-xvfb.sh" pvbatch "$scene" --png "$png"
echo "demo: picture at $png"
