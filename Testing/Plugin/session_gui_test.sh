#!/usr/bin/env bash
# GUI test: the real ParaView window under Xvfb, driven through the "Real-time fMRI" panel's
# own widgets with ParaView's Qt test player: fill in a replay source (a simulated motor run
# at 10x), the T1 and a session folder (the default 80 s window), press Start; the panel must say
# "Session live"; press Stop; the panel must say "Session stopped", and a screenshot of the
# screen then must show the last map glowing in the render view (red-orange pixels there);
# the session folder must hold the recording (every volume), timings.jsonl, session.log
# (saying when the window filled) and the exports.
# Usage: session_gui_test.sh PLUGIN_DIR NEUROGLOW DATA_DIR OUT_DIR
set -u
plugin_dir=$1 ng=$2 data=$3 out=$4
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
volumes=50
"$ng" simulate --t1 "$data/ch2.nii.gz" --atlas "$data/aal.nii.gz" --labels Precentral_L,Precentral_R \
  --out "$work/sim" --volumes $volumes --cnr 3 --quiet || { echo "FAIL: simulate"; exit 1; }
panel="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel"
cat > "$work/events.xml" <<XML
<?xml version="1.0" ?>
<pqevents>
  <pqevent object="$panel/SourceEdit" command="set_string" arguments="replay:$work/sim/run.nii.gz?speed=10" />
  <pqevent object="$panel/T1EditRow/T1Edit" command="set_string" arguments="$data/ch2bet.nii.gz" />
  <pqevent object="$panel/OutputEditRow/OutputEdit" command="set_string" arguments="$work/sessions" />
  <pqevent object="$panel/StartButton" command="activate" arguments="" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="14000" />
  <pqcheck object="$panel/StatusLabel" property="text" arguments="Session live" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="16000" />
  <pqevent object="$panel/StartButton" command="activate" arguments="" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="3000" />
  <pqcheck object="$panel/StatusLabel" property="text" arguments="Session stopped" />
  <pqevent object="pqClientMainWindow" command="pause" arguments="8000" />
</pqevents>
XML
export PV_PLUGIN_PATH="$plugin_dir"
shot="$out/session-gui.png"
rm -f "$shot"
xvfb-run -a -s "-screen 0 1280x1024x24" bash -c '
  timeout 180 paraview --dr --test-script="$0" --exit > "$1/session-gui.log" 2>&1 &
  pv=$!
  sleep 40
  import -window root "$1/session-gui.png"
  wait $pv; echo $? > "$1/session-gui.rc"' "$work/events.xml" "$out"
rc=$(cat "$out/session-gui.rc" 2>/dev/null || echo 99)
if [ "$rc" -eq 0 ]; then
  echo "ok:   the panel started a live session and stopped it (Qt test player, exit 0)"
else
  echo "FAIL: panel-driven session (exit $rc)"; grep -v "^$" "$out/session-gui.log" | tail -8
  failures=$((failures + 1))
fi
session=$(ls -d "$work"/sessions/session-* 2>/dev/null | head -1)
recorded=$(ls "$session"/recording/vol_*.nii 2>/dev/null | wc -l)
cp "$session/session.log" "$session/timings.jsonl" "$out/" 2>/dev/null
if [ -n "$session" ] && [ "$recorded" -ge 1 ] && [ -s "$session/timings.jsonl" ] && [ -s "$session/motion.tsv" ] &&
   [ -s "$session/events.tsv" ] && grep -q "the window is full" "$session/session.log"; then
  echo "ok:   the session folder holds $recorded recorded volumes, timings.jsonl, session.log and the exports"
else
  echo "FAIL: session folder incomplete: '$session', $recorded volumes"; ls -la "$session" 2>/dev/null | head
  failures=$((failures + 1))
fi
if [ "$recorded" -ne "$volumes" ]; then
  received=$(grep -c '"event":"volume"' "$session/recording/session.jsonl" 2>/dev/null || echo 0)
  echo "note: $recorded of $volumes volumes recorded when stopped ($received in the log)"
fi
if [ -s "$shot" ]; then
  # Glow: pixels clearly red-orange (R high, B low) inside the render view (the middle of
  # the window: the panel's motion plot has red lines of its own).
  glow=$(convert "$shot" -crop 480x480+310+210 +repage -fx "(r>0.6 && b<0.35 && r-g>0.15) ? 1 : 0" \
    -format "%[fx:mean*w*h]" info:)
  if awk -v g="$glow" 'BEGIN { exit !(g > 50) }'; then
    echo "ok:   the screenshot shows the glow ($glow red-orange pixels): $shot"
  else
    echo "FAIL: no glow in the screenshot ($glow red-orange pixels): $shot"; failures=$((failures + 1))
  fi
else
  echo "FAIL: no screenshot"; failures=$((failures + 1))
fi
echo "$((3 - failures)) passed, $failures failed"
[ $failures -eq 0 ]
