#!/usr/bin/env bash
# GUI smoke test: the real ParaView window under Xvfb, with the plugin auto-loaded, and the
# demo (scripts/demo.sh) in the GUI and headless.
#  1. ParaView's Qt test player finds the "Real-time fMRI" dock panel (dock_panel.xml);
#     a missing panel or a wrong label fails it.
#  2. ParaView opens the Colin27 scene; a screenshot of the whole screen is saved and must
#     show the window (not a blank screen).
#  3. The scene says it glows (the NeuroGlow Volume with the simulated activation).
#  4. The live demo as a fresh clone's `bash scripts/demo.sh` opens it: demo.sh itself runs on
#     this test's Xvfb (so it takes its GUI path: NEUROGLOW_LIVE=1 paraview --script=the scene,
#     in the environment it sets) and hands ParaView's Qt test player live_demo.xml
#     (NEUROGLOW_DEMO_TEST_SCRIPT). While the session runs, the panel must show its settings
#     (the replay source the scene started, the T1, the session folder, period and window)
#     and a Stop button; ParaView's "Output Messages" window must never have opened (it opens
#     on the first warning); the panel's Stop must stop the session.
#  5. Without a display, scripts/demo.sh renders the glowing scene headless (an Xvfb of its
#     own) to the PNG it names, which must not be blank.
# Usage: gui_smoke_test.sh PLUGIN_DIR SCENE_SCRIPT DATA_DIR OUT_DIR
set -u
plugin_dir=$1 scene=$2 data=$3 out=$4
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
export PV_PLUGIN_PATH="$plugin_dir" NEUROGLOW_DATA="$data"
export NEUROGLOW_SOURCE_DIR=$(cd "$here/../.." && pwd)
failures=0

"$here/../Scripts/with-xvfb.sh" \
  timeout 120 paraview --dr --test-script="$here/dock_panel.xml" --exit > "$out/dock_panel.log" 2>&1
rc=$?
if [ $rc -eq 0 ]; then
  echo "ok:   dock panel found with its status label"
else
  echo "FAIL: dock panel check (exit $rc)"; grep -E "critical|Couldn't find" "$out/dock_panel.log" | head -5
  failures=$((failures + 1))
fi

shot="$out/paraview-window.png"
rm -f "$shot"
report="$out/scene-report.txt"
rm -f "$report"
export NEUROGLOW_SCENE_REPORT="$report"
"$here/../Scripts/with-xvfb.sh" bash -c '
  paraview --dr --script="$0" > "$1/paraview-window.log" 2>&1 &
  pv=$!
  for i in $(seq 1 90); do
    sleep 1
    grep -q "neuroglow_scene: .* shown" "$NEUROGLOW_SCENE_REPORT" 2>/dev/null && break
  done
  sleep 5
  import -window root "$1/paraview-window.png"
  kill $pv; wait $pv 2>/dev/null; true' "$scene" "$out"
if grep -q "neuroglow_scene: .* shown" "$report" 2>/dev/null && [ -s "$shot" ]; then
  spread=$(convert "$shot" -colorspace Gray -format "%[fx:standard_deviation]" info:)
  if awk -v s="$spread" 'BEGIN { exit !(s > 0.05) }'; then
    echo "ok:   ParaView window showed the scene; screenshot $shot (grey std $spread)"
  else
    echo "FAIL: screenshot $shot is nearly uniform (grey std $spread)"; failures=$((failures + 1))
  fi
else
  echo "FAIL: ParaView did not show the scene"; tail -5 "$out/paraview-window.log"
  failures=$((failures + 1))
fi
if grep -q "glowing with a simulated motor activation" "$report" 2>/dev/null; then
  echo "ok:   the scene glows (NeuroGlow Volume with the simulated activation)"
else
  echo "FAIL: the scene has no glow: $(cat "$report" 2>/dev/null)"; failures=$((failures + 1))
fi

# The build folder whose plugin this is (demo.sh finds the plugin under it the same way).
build=$(cd "$plugin_dir/../../../.." && pwd)
live=$(mktemp -d)
trap 'rm -rf "$live"' EXIT
sed -e "s|@LIVE_FOLDER@|$live/demo|g" -e "s|@DATA@|$data|g" "$here/live_demo.xml" > "$live/live_demo.xml"
# Without what the checks above exported: demo.sh must set the plugin path, the CLI and the
# source folder itself. The tree is built (NEUROGLOW_SKIP_SETUP: no setup.sh, which would
# reconfigure and rebuild the tree under test).
"$here/../Scripts/with-xvfb.sh" env -u PV_PLUGIN_PATH -u NEUROGLOW_CLI -u NEUROGLOW_SOURCE_DIR \
  -u NEUROGLOW_SCENE_REPORT -u NEUROGLOW_T1 NEUROGLOW_BUILD="$build" NEUROGLOW_SKIP_SETUP=1 NEUROGLOW_LIVE_FOLDER="$live/demo" \
  NEUROGLOW_DEMO_TEST_SCRIPT="$live/live_demo.xml" timeout 300 bash "$here/../../scripts/demo.sh" \
  > "$out/live-demo.log" 2>&1
rc=$?
if [ $rc -eq 0 ] && grep -q "demo: opening ParaView on a live demo session" "$out/live-demo.log"; then
  echo "ok:   scripts/demo.sh's live demo: the panel showed the running session's settings and stopped it; no output messages window"
else
  echo "FAIL: scripts/demo.sh's live demo (exit $rc)"
  grep -E "Expecting|Couldn't find|demo:|[Ee]rror" "$out/live-demo.log" | head -8
  failures=$((failures + 1))
fi

rm -f "$build/neuroglow-demo.png"
env -u DISPLAY -u PV_PLUGIN_PATH -u NEUROGLOW_CLI -u NEUROGLOW_SOURCE_DIR -u NEUROGLOW_SCENE_REPORT -u NEUROGLOW_T1 \
  NEUROGLOW_BUILD="$build" NEUROGLOW_SKIP_SETUP=1 timeout 200 bash "$here/../../scripts/demo.sh" \
  > "$out/headless-demo.log" 2>&1
rc=$?
picture=$(sed -n 's/^demo: picture at //p' "$out/headless-demo.log")
spread=$([ -s "$picture" ] && convert "$picture" -colorspace Gray -format "%[fx:standard_deviation]" info: || echo 0)
if [ $rc -eq 0 ] && grep -q "glowing with a simulated motor activation" "$out/headless-demo.log" &&
  awk -v s="$spread" 'BEGIN { exit !(s > 0.05) }'; then
  echo "ok:   scripts/demo.sh without a display rendered the glowing scene to $picture (grey std $spread)"
else
  echo "FAIL: scripts/demo.sh headless (exit $rc, picture '$picture', grey std $spread)"
  tail -5 "$out/headless-demo.log"
  failures=$((failures + 1))
fi
echo "$((5 - failures)) passed, $failures failed"
[ $failures -eq 0 ]
