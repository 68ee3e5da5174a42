#!/usr/bin/env bash
# GUI test: the real ParaView window under Xvfb, driven through the "Real-time fMRI" panel's
# own widgets with ParaView's Qt test player (the panel's timers are registered with it, so
# the panel updates between the played events):
#  1. a replay source (a simulated motor run at 4x, still running at the Stop), the T1 and a session folder, Start; the
#     panel must say "Session live"; once the window is full a screenshot of the operator's
#     window must show the glow in the render view;
#  2. the subject display, switched on before the start (a window on screen 1, mirroring the
#     camera, with the paradigm cue): a screenshot must show its cue border (green or red) and
#     the glow inside;
#  3. Stop: "Session stopped", the session folder holds the recording, timings, log, exports
#     and the slice mosaic PNG;
#  4. Start again on a source that fails mid-run (a folder replay with a truncated volume in
#     the middle): live again, the failure logged and skipped, Stop: "Session stopped" — the
#     GUI stays usable through a stop/start and a source error;
#  5. neurofeedback on the simulated activation (its mask as the region) with the subject's
#     thermometer on: the screenshots must show the thermometer's bar at two different heights
#     (the value moving with the paradigm), and feedback.jsonl one value per acquisition;
#  6. the panel's display latency figures (recorded as shown, NEUROGLOW_PANEL_RECORD) are the
#     first session's arrival -> displayed times in its timings.jsonl, where displayed is
#     when the view held the map's glow, and the session kept up at 4x (no backlog after acquisition 10).
# Usage: session_gui_test.sh PLUGIN_DIR NEUROGLOW DATA_DIR OUT_DIR
set -u
plugin_dir=$1 ng=$2 data=$3 out=$4
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0 checks=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); checks=$((checks + 1)); }
pass() { echo "ok:   $*"; checks=$((checks + 1)); }
volumes=200
"$ng" simulate --t1 "$data/ch2.nii.gz" --atlas "$data/aal.nii.gz" --labels Precentral_L,Precentral_R \
  --out "$work/sim" --volumes $volumes --cnr 3 --quiet || { echo "FAIL: simulate"; exit 1; }
# The second run: 16 volumes as files, the 8th truncated to half its size.
/usr/bin/python3 - "$work/sim/run.nii.gz" "$work/faulty" <<'PY' || { echo "FAIL: split"; exit 1; }
import os, sys, nibabel as nib
run = nib.load(sys.argv[1]); os.makedirs(sys.argv[2])
for t in range(16):
    path = os.path.join(sys.argv[2], "vol_%04d.nii" % t)
    nib.save(nib.Nifti1Image(run.dataobj[..., t], run.affine), path)
    if t == 7:
        size = os.path.getsize(path)
        with open(path, "r+b") as f: f.truncate(size // 2)
PY
/usr/bin/python3 -c "import sys, nibabel as nib, numpy as np; t = nib.load(sys.argv[1]);
nib.save(nib.Nifti1Image((t.get_fdata() > 0).astype(np.uint8), t.affine), sys.argv[2])" \
  "$work/sim/truth/activation.nii.gz" "$work/motor.nii.gz" || { echo "FAIL: mask"; exit 1; }
panel="pqClientMainWindow/pqNeuroGlowDockWindow/NeuroGlowSessionPanel"
pauses() { for _ in $(seq "$1"); do echo '  <pqevent object="pqClientMainWindow" command="pause" arguments="1000" />'; done; }
cat > "$work/events.xml" <<XML
<?xml version="1.0" ?>
<pqevents>
  <pqevent object="$panel/SourceEdit" command="set_string" arguments="replay:$work/sim/run.nii.gz?speed=4" />
  <pqevent object="$panel/T1EditRow/T1Edit" command="set_string" arguments="$data/ch2bet.nii.gz" />
  <pqevent object="$panel/OutputEditRow/OutputEdit" command="set_string" arguments="$work/sessions" />
  <pqevent object="$panel/FeedbackGroup/FeedbackRegionEditRow/FeedbackRegionEdit" command="set_string" arguments="$work/motor.nii.gz" />
  <pqevent object="$panel/FeedbackGroup/FeedbackThermometerBox" command="set_boolean" arguments="true" />
  <pqevent object="$panel/SubjectGroup/SubjectWindowRow/SubjectFullScreenBox" command="set_boolean" arguments="false" />
  <pqevent object="$panel/SubjectGroup/SubjectWindowRow/SubjectShowBox" command="set_boolean" arguments="true" />
  <pqevent object="$panel/StartButton" command="activate" arguments="" />
$(pauses 12)
  <pqcheck object="$panel/StatusLabel" property="text" arguments="Session live" />
$(pauses 40)
  <pqevent object="$panel/StartButton" command="activate" arguments="" />
$(pauses 3)
  <pqcheck object="$panel/StatusLabel" property="text" arguments="Session stopped" />
  <pqevent object="$panel/SourceEdit" command="set_string" arguments="replay:$work/faulty?speed=5&amp;tr=2" />
  <pqevent object="$panel/StartButton" command="activate" arguments="" />
$(pauses 10)
  <pqcheck object="$panel/StatusLabel" property="text" arguments="Session live" />
  <pqevent object="$panel/StartButton" command="activate" arguments="" />
$(pauses 3)
  <pqcheck object="$panel/StatusLabel" property="text" arguments="Session stopped" />
</pqevents>
XML
export PV_PLUGIN_PATH="$plugin_dir" NEUROGLOW_PANEL_RECORD="$work/panel.txt"
rm -f "$out"/session-gui*.png "$out"/subject-display.png
# Screenshots from outside, every 3 s from when the first session's window is full until
# ParaView exits: the
# GUI draws only between the played events, so some shots are older than others; the checks
# below take the best one. The subject's window (640x480) covers the operator's top left.
"$(dirname "$0")/../Scripts/with-xvfb.sh" bash -c '
  timeout 400 paraview --dr --test-script="$0" --exit > "$1/session-gui.log" 2>&1 &
  pv=$!
  for _ in $(seq 900); do
    grep -qs "the window is full" "$2"/sessions/session-*/session.log && break; sleep 0.1
  done
  for n in $(seq 30); do
    sleep 3; kill -0 $pv 2>/dev/null || break; import -window root "$2/shot-$n.png"
  done
  wait $pv; echo $? > "$1/session-gui.rc"' "$work/events.xml" "$out" "$work"
rc=$(cat "$out/session-gui.rc" 2>/dev/null || echo 99)
if [ "$rc" -eq 0 ]; then
  pass "the panel started, stopped, started on a faulty source and stopped again (Qt test player, exit 0)"
else
  fail "panel-driven sessions (exit $rc)"; grep -v "^$" "$out/session-gui.log" | tail -8
fi
sessions=($(ls -d "$work"/sessions/session-* 2>/dev/null))
if [ ${#sessions[@]} -ne 2 ]; then
  fail "expected two session folders, found ${#sessions[@]}"
fi
first=${sessions[0]:-none} second=${sessions[1]:-none}
recorded=$(ls "$first"/recording/vol_*.nii 2>/dev/null | wc -l)
cp "$first/session.log" "$first/timings.jsonl" "$out/" 2>/dev/null
if [ "$recorded" -ge 40 ] && [ -s "$first/timings.jsonl" ] && [ -s "$first/motion.tsv" ] && [ -s "$first/events.tsv" ] &&
   [ -s "$first/activity.nii.gz" ] && [ -s "$first/activity_mosaic.png" ] && grep -q "the window is full" "$first/session.log" &&
   [ -s "$first/session_command.json" ] && grep -q "Not for diagnosis alone" "$first/report.html"; then
  pass "the first session folder holds $recorded recorded volumes, timings, log, exports, the slice mosaic PNG and the report"
else
  fail "first session folder incomplete: '$first', $recorded volumes"; ls -la "$first" 2>/dev/null | head -20
fi
if grep -q "skipped" "$second/session.log" 2>/dev/null && [ "$(ls "$second"/recording/vol_*.nii 2>/dev/null | wc -l)" -ge 10 ]; then
  pass "the second session logged the truncated volume ($(grep -m1 skipped "$second/session.log" | cut -c1-90)...) and went on"
else
  fail "second session: no skipped volume logged, or too few recorded"; tail -5 "$second/session.log" 2>/dev/null
fi
cp "$work/panel.txt" "$out/" 2>/dev/null
if /usr/bin/python3 - "$work/panel.txt" "$first/timings.jsonl" "$first/session.log" <<'PY'; then
import json, re, sys
panel, timings, log = sys.argv[1:4]
lines = [json.loads(l) for l in open(timings)]
shown = [t for t in lines if "frame_done_s" in t]
truth = {round(1000 * (t["displayed_s"] - t["arrival_s"])) for t in shown}
figures = [int(m.group(1)) for m in re.finditer(r"display latency (\d+) ms", open(panel).read())]
figures = [f for f in figures if f > 0]
unmatched = [f for f in figures if not any(abs(f - t) <= 1 for t in truth)]
# Volumes that arrive while the first is co-registered to the T1 wait for it: about 2 s here,
# up to 4 s while the T1's brain is extracted on the other core at the same moment (a replay
# starts with the session; a scanner starts after the operator, when the brain is ready), so
# 8 volumes at 4x. From then on (acquisition 10) there must be no backlog: every "catching up"
# must be followed by "caught up at acquisition N <= 10".
late, behind = [], None
for l in open(log):
    if "catching up" in l:
        behind = l
    m = re.search(r"caught up at acquisition (\d+)", l)
    if m and behind:
        if int(m.group(1)) > 10:
            late.append(behind)
        behind = None
late += [behind] if behind else []
ok = len(shown) >= 5 and len(figures) >= 5 and not unmatched
ok = ok and all(t["frame_done_s"] >= t["displayed_s"] >= t["lit_s"] >= t["processed_s"] for t in shown)
print("%d maps shown by the view; panel figures %s; not in timings.jsonl: %s; median %d ms" % (
    len(shown), figures[:12], unmatched, sorted(truth)[len(truth) // 2] if truth else -1))
if late:
    print("catching up: " + late[0].strip())
sys.exit(0 if ok and not late else 1)
PY
  pass "the panel's latency figures are timings.jsonl's arrival -> displayed, and the session kept up at 4x"
else
  fail "panel latency against timings.jsonl, or the session fell behind (above)"
fi
# Red-orange glow pixels (R high, B low) in a region of a screenshot.
glow() { convert "$1" -crop "$2" +repage -fx "(r>0.6 && b<0.35 && r-g>0.15) ? 1 : 0" -format "%[fx:mean*w*h]" info:; }
best_operator=0 best_subject=0 best_border=0
for shot in "$work"/shot-*.png; do
  [ -s "$shot" ] || continue
  g=$(glow "$shot" 420x280+300+490) # the render view below the subject's window, above the orientation axes (red X)
  if awk -v g="$g" -v b="$best_operator" 'BEGIN { exit !(g > b) }'; then best_operator=$g; cp "$shot" "$out/session-gui.png"; fi
  # The subject's window at the screen's corner: the cue is its border, the glow inside.
  border=$(convert "$shot" -crop 600x20+20+10 +repage -fx "((g>0.7 && r<0.2) || (r>0.8 && g<0.2)) ? 1 : 0" -format "%[fx:mean]" info:)
  g=$(glow "$shot" 490x380+50+50) # the view, left of the thermometer's column
  if awk -v b="$border" -v g="$g" -v s="$best_subject" 'BEGIN { exit !(b > 0.9 && g > s) }'; then
    best_subject=$g best_border=$border; cp "$shot" "$out/subject-display.png"
  fi
done
# The thermometer (the subject's window is 640x480 at the corner: its bar is 28 px wide at
# x 559-586, y 54-425): the height of its orange (or grey, held) fill from the bottom.
heights=$(for shot in "$work"/shot-*.png; do
  [ -s "$shot" ] && convert "$shot" -crop 20x372+563+54 +repage \
    -fx "(r>0.9 && g>0.5 && g<0.75 && b<0.1) || (abs(r-0.5)<0.03 && abs(g-0.5)<0.03 && abs(b-0.5)<0.03) ? 1 : 0" \
    -format "%[fx:round(mean*h)]\n" info:
done | grep -vx 0 | sort -n | uniq | tr '\n' ' ')
distinct=$(wc -w <<< "$heights")
values=$(grep -c '"index"' "${sessions[0]:-none}/feedback.jsonl" 2>/dev/null || echo 0)
if [ "$distinct" -ge 2 ] && [ "$values" -ge 40 ]; then
  pass "the subject's thermometer moved with the feedback (fill heights $heights px; $values values in feedback.jsonl)"
else
  fail "thermometer: fill heights '$heights' (need two different), $values values in feedback.jsonl"
fi
if awk -v g="$best_operator" 'BEGIN { exit !(g > 50) }'; then pass "the operator's view shows the glow ($best_operator pixels): $out/session-gui.png"
else fail "no glow in the operator's screenshots (at most $best_operator pixels)"; fi
if awk -v g="$best_subject" 'BEGIN { exit !(g > 20) }'; then
  pass "the subject display shows the cue (border ${best_border} green/red) and the glow ($best_subject pixels): $out/subject-display.png"
else
  fail "subject display: no screenshot with a green/red cue border and the glow"
fi
cp "$work"/shot-*.png "$out/" 2>/dev/null
echo "$((checks - failures)) passed, $failures failed"
[ $failures -eq 0 ]
