#!/usr/bin/env bash
# GUI test of client-server mode (issue #23): the real ParaView window connected to a pvserver
# on loopback (the plugin loaded on both sides from PV_PLUGIN_PATH), driven through the
# "Real-time fMRI" panel's own widgets with ParaView's Qt test player:
#  1. a replay (a simulated motor run at 6x), the T1 and a session folder, Start: the panel
#     says "Session live", so its status came from the server's session through the proxy;
#  2. the counts the panel shows (NEUROGLOW_PANEL_RECORD) rise to every volume replayed;
#  3. a screenshot of the window shows the glow the server drew in the render view, and the
#     subject display (its own render view of the server's data, the image delivered to the
#     client) shows it too, inside its paradigm cue border, whose colour the client reads from
#     the server's acquisition clock;
#  4. Stop: "Session stopped"; the session folder (the server's: on loopback, the same disk)
#     holds the recording and the exports, and the panel's slice mosaic shows an image.
# Usage: client_server_gui_test.sh PLUGIN_DIR NEUROGLOW DATA_DIR OUT_DIR
set -u
plugin_dir=$1 ng=$2 data=$3 out=$4
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
work=$(mktemp -d)
trap 'cp "$work"/shot-*.png "$out/" 2>/dev/null; rm -rf "$work"' EXIT
failures=0 checks=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); checks=$((checks + 1)); }
pass() { echo "ok:   $*"; checks=$((checks + 1)); }
volumes=70
"$ng" simulate --t1 "$data/ch2.nii.gz" --atlas "$data/aal.nii.gz" --labels Precentral_L,Precentral_R \
  --out "$work/sim" --volumes $volumes --cnr 5 --quiet || { echo "FAIL: simulate"; exit 1; }
panel="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel"
pauses() { for _ in $(seq "$1"); do echo '  <pqevent object="pqClientMainWindow" command="pause" arguments="1000" />'; done; }
cat > "$work/events.xml" <<XML
<?xml version="1.0" ?>
<pqevents>
  <pqevent object="$panel/SourceEdit" command="set_string" arguments="replay:$work/sim/run.nii.gz?speed=6" />
  <pqevent object="$panel/T1EditRow/T1Edit" command="set_string" arguments="$data/ch2bet.nii.gz" />
  <pqevent object="$panel/OutputEditRow/OutputEdit" command="set_string" arguments="$work/sessions" />
  <pqevent object="$panel/SubjectGroup/SubjectWindowRow/SubjectFullScreenBox" command="set_boolean" arguments="false" />
  <pqevent object="$panel/SubjectGroup/SubjectCameraBox" command="set_string" arguments="fixed camera" />
  <pqevent object="$panel/SubjectGroup/SubjectWindowRow/SubjectShowBox" command="set_boolean" arguments="true" />
  <pqevent object="$panel/StartButton" command="activate" arguments="" />
$(pauses 10)
  <pqcheck object="$panel/StatusLabel" property="text" arguments="Session live" />
$(pauses 22)
  <pqevent object="$panel/StartButton" command="activate" arguments="" />
$(pauses 3)
  <pqcheck object="$panel/StatusLabel" property="text" arguments="Session stopped" />
</pqevents>
XML
export PV_PLUGIN_PATH="$plugin_dir" NEUROGLOW_PANEL_RECORD="$work/panel.txt"
rm -f "$out"/client-server-gui*.png
# The server (its own Xvfb) from client_server_test.sh; the window in an Xvfb of its own,
# screenshots every 3 s once the session's window is full, as in session_gui_test.sh.
bash "$here/client_server_test.sh" 1 gui "$here/../Scripts/with-xvfb.sh" bash -c '
  timeout 300 paraview --server-url="$NEUROGLOW_SERVER_URL" --dr --test-script="$0" --exit > "$1/client-server-gui.log" 2>&1 &
  pv=$!
  for _ in $(seq 900); do
    grep -qs "the window is full" "$2"/sessions/session-*/session.log && break; sleep 0.1
  done
  for n in $(seq 12); do
    sleep 3; kill -0 $pv 2>/dev/null || break; import -window root "$2/shot-$n.png"
  done
  wait $pv; echo $? > "$1/client-server-gui.rc"' "$work/events.xml" "$out" "$work" > "$work/server.txt" 2>&1
rc=$(cat "$out/client-server-gui.rc" 2>/dev/null || echo 99)
if [ "$rc" -eq 0 ]; then
  pass "the panel connected to a pvserver started a session, saw it live and stopped it (Qt test player, exit 0)"
else
  fail "panel-driven session on the server (exit $rc)"; grep -v "^$" "$out/client-server-gui.log" | tail -8; tail -8 "$work/server.txt"
fi
session=$(ls -d "$work"/sessions/session-* 2>/dev/null | head -1)
recorded=$(ls "$session"/recording/vol_*.nii 2>/dev/null | wc -l)
if [ "$recorded" -ge 50 ] && [ -s "$session/activity.nii.gz" ] && [ -s "$session/report.html" ]; then
  pass "the server's session folder holds $recorded recorded volumes, the exports and the report"
else
  fail "session folder '$session': $recorded volumes"; ls -la "$session" 2>/dev/null | head
fi
cp "$work/panel.txt" "$out/client-server-panel.txt" 2>/dev/null
# The panel's counts line as shown: "N received, N recorded, N processed, ...".
shown=$(grep -o "[0-9]* processed" "$work/panel.txt" 2>/dev/null | awk '{print $1}' | sort -n | tail -1)
if [ "${shown:-0}" -ge "$recorded" ] && [ "$recorded" -gt 0 ]; then
  pass "the panel's counts, read through the proxy, reached every recorded volume (processed $shown)"
else
  fail "the panel showed at most '${shown:-none}' processed of $recorded"; tail -3 "$work/panel.txt" 2>/dev/null
fi
glow() { convert "$1" -crop "$2" +repage -fx "(r>0.6 && b<0.35 && r-g>0.15) ? 1 : 0" -format "%[fx:mean*w*h]" info:; }
best=0 best_subject=0
for shot in "$work"/shot-*.png; do
  [ -s "$shot" ] || continue
  g=$(glow "$shot" 420x280+300+490) # the render view below the subject's window (640x480 at the corner)
  if awk -v g="$g" -v b="$best" 'BEGIN { exit !(g > b) }'; then best=$g; cp "$shot" "$out/client-server-gui.png"; fi
  border=$(convert "$shot" -crop 600x20+20+10 +repage -fx "((g>0.7 && r<0.2) || (r>0.8 && g<0.2)) ? 1 : 0" -format "%[fx:mean]" info:)
  g=$(glow "$shot" 490x380+50+50)
  if awk -v b="$border" -v g="$g" -v s="$best_subject" 'BEGIN { exit !(b > 0.9 && g > s) }'; then
    best_subject=$g; cp "$shot" "$out/client-server-subject.png"
  fi
done
if awk -v g="$best" 'BEGIN { exit !(g > 50) }'; then pass "the render view shows the glow the server drew ($best pixels): $out/client-server-gui.png"
else fail "no glow in the window's screenshots (at most $best pixels)"; fi
if awk -v g="$best_subject" 'BEGIN { exit !(g > 20) }'; then
  pass "the subject display shows the cue border and the server's glow ($best_subject pixels): $out/client-server-subject.png"
else
  fail "subject display: no screenshot with a green/red cue border and the glow"
fi
echo "$((checks - failures)) passed, $failures failed"
[ $failures -eq 0 ]
