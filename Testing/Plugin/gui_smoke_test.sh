#!/usr/bin/env bash
# GUI smoke test: the real ParaView window under Xvfb, with the plugin auto-loaded.
#  1. ParaView's Qt test player finds the "Real-time fMRI" dock panel (dock_panel.xml);
#     a missing panel or a wrong label fails it.
#  2. ParaView opens the Colin27 scene; a screenshot of the whole screen is saved and must
#     show the window (not a blank screen).
#  3. The scene says it glows (the NeuroGlow Volume with the simulated activation).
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
echo "$((3 - failures)) passed, $failures failed"
[ $failures -eq 0 ]
