#!/usr/bin/env bash
# Every CLI path given bad input must print exactly one line starting "neuroglow:" on
# stderr, nothing that looks like a crash, and exit with code 2.
# Usage: bad_input_test.sh NEUROGLOW DATA_DIR
set -u
ng=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passes=0

head -c 300000 "$data/ch2.nii.gz" > "$work/truncated.nii.gz"
echo "plain text, not an image" > "$work/junk.nii"
cp "$data/MR_small.dcm" "$work/dicom.nii.gz"

expect_refusal() { # description, expected text, command...
  local what=$1 expected=$2
  shift 2
  "$@" > "$work/out" 2> "$work/err"
  local rc=$?
  local lines
  lines=$(wc -l < "$work/err")
  if [ $rc -ne 2 ] || [ "$lines" -ne 1 ] || ! grep -q "^neuroglow: " "$work/err" ||
     ! grep -qF -- "$expected" "$work/err" || grep -qiE "terminate|abort|segmentation|exception" "$work/err"; then
    echo "FAIL: $what: exit $rc, $lines stderr lines, wanted one line containing '$expected':"
    sed 's/^/    /' "$work/err"
    failures=$((failures + 1))
  else
    echo "ok:   $what -> $(cat "$work/err")"
    passes=$((passes + 1))
  fi
}

t1="$data/ch2.nii.gz"
atlas="$data/aal.nii.gz"
sim=(simulate --atlas "$atlas" --labels Precentral_L --out "$work/sim" --volumes 3)

expect_refusal "info: missing file" "no such file" "$ng" info "$work/absent.nii.gz"
expect_refusal "info: not NIfTI" "not a NIfTI-1 file" "$ng" info "$work/junk.nii"
expect_refusal "info: DICOM named .nii.gz" "not a NIfTI-1 file" "$ng" info "$work/dicom.nii.gz"
expect_refusal "info: truncated .nii.gz" "truncated" "$ng" info "$work/truncated.nii.gz"
expect_refusal "info: no file given" "FILE is required" "$ng" info
expect_refusal "simulate: missing T1" "no such file" "$ng" "${sim[@]}" --t1 "$work/absent.nii.gz"
expect_refusal "simulate: T1 not NIfTI" "not a NIfTI-1 file" "$ng" "${sim[@]}" --t1 "$work/junk.nii"
expect_refusal "simulate: truncated T1" "truncated" "$ng" "${sim[@]}" --t1 "$work/truncated.nii.gz"
expect_refusal "simulate: 4D where 3D is needed" "3D volume is needed" "$ng" "${sim[@]}" --t1 "$data/fmri1.nii.gz"
expect_refusal "simulate: truncated atlas" "truncated" "$ng" simulate --t1 "$t1" --atlas "$work/truncated.nii.gz" --labels 1 --out "$work/sim"
expect_refusal "simulate: unknown label name" "unknown label 'Hippocampus_Middle'" "$ng" simulate --t1 "$t1" --atlas "$atlas" --labels Hippocampus_Middle --out "$work/sim"
expect_refusal "simulate: label not in atlas" "does not occur" "$ng" simulate --t1 "$t1" --atlas "$atlas" --labels 500 --out "$work/sim"
expect_refusal "simulate: bad option value" "--tr" "$ng" "${sim[@]}" --t1 "$t1" --tr -2
expect_refusal "simulate: malformed matrix" "--matrix" "$ng" "${sim[@]}" --t1 "$t1" --matrix 64,64
expect_refusal "simulate: unwritable output" "cannot" "$ng" simulate --t1 "$t1" --atlas "$atlas" --labels 1 --volumes 2 --out /proc/neuroglow-cannot-write
expect_refusal "unknown subcommand" "unknown command 'frobnicate'" "$ng" frobnicate
expect_refusal "activity: missing run" "no such file" "$ng" activity "$work/absent.nii.gz" --period 40 --out "$work/map.nii.gz"
expect_refusal "activity: 3D where a run is needed" "a 4D run is needed" "$ng" activity "$t1" --period 40 --out "$work/map.nii.gz"
expect_refusal "activity: truncated run" "truncated" "$ng" activity "$work/truncated.nii.gz" --period 40 --out "$work/map.nii.gz"
printf 'onset\tduration\ttrial_type\n4\t2\tfinger\nsoon\t2\tfinger\n' > "$work/bad_events.tsv"
expect_refusal "activity: events row that does not parse" "bad_events.tsv:3: onset \"soon\" is not a finite number" "$ng" activity "$data/fmri1.nii.gz" --events "$work/bad_events.tsv" --out "$work/map.nii.gz"
printf 'onset\tduration\ttrial_type\n4\t2\tfinger\n' > "$work/events.tsv"
expect_refusal "activity: contrast naming no condition" "no condition \"foot\" in the design (it has: finger)" "$ng" activity "$data/fmri1.nii.gz" --events "$work/events.tsv" --contrast finger-foot --out "$work/map.nii.gz"
expect_refusal "activity: a design of another kind" "a task design is a BIDS events .tsv or a BrainVoyager .prt" "$ng" activity "$data/fmri1.nii.gz" --events "$data/ch2.nii.gz" --out "$work/map.nii.gz"
expect_refusal "activity: no period" "give the design as --period (blocks) or --events" "$ng" activity "$data/fmri1.nii.gz" --out "$work/map.nii.gz"
expect_refusal "activity: unknown method" "--method" "$ng" activity "$data/fmri1.nii.gz" --period 40 --method svm --out "$work/map.nii.gz"
printf 'volume\tm00\n0\t1\n' > "$work/motion.tsv"
expect_refusal "activity: malformed motion file" "not 13 numbers" "$ng" activity "$data/fmri1.nii.gz" --period 40 --motion "$work/motion.tsv" --out "$work/map.nii.gz"
expect_refusal "activity: motion regressors without the motion" "--nuisance motion needs the run's realignment" "$ng" activity "$data/fmri1.nii.gz" --period 40 --nuisance motion --out "$work/map.nii.gz"
expect_refusal "activity: an unknown nuisance" "--nuisance" "$ng" activity "$data/fmri1.nii.gz" --period 40 --nuisance heartbeat --out "$work/map.nii.gz"
expect_refusal "activity: FD censoring without the motion" "--censor-fd needs the run's realignment to compute FD from, --motion MOTION.tsv" "$ng" activity "$data/fmri1.nii.gz" --period 40 --censor-fd 0.9 --out "$work/map.nii.gz"
expect_refusal "activity: a zero FD censoring threshold" "--censor-fd must be a positive framewise displacement in mm, not 0" "$ng" activity "$data/fmri1.nii.gz" --period 40 --motion "$work/motion.tsv" --censor-fd 0 --out "$work/map.nii.gz"
expect_refusal "activity: a negative FD censoring threshold" "--censor-fd must be a positive framewise displacement in mm, not -0.5" "$ng" activity "$data/fmri1.nii.gz" --period 40 --motion "$work/motion.tsv" --censor-fd -0.5 --out "$work/map.nii.gz"
expect_refusal "activity: an FD censoring threshold that is no number" "--censor-fd = 1mm" "$ng" activity "$data/fmri1.nii.gz" --period 40 --motion "$work/motion.tsv" --censor-fd 1mm --out "$work/map.nii.gz"
expect_refusal "activity: negative window" "positive" "$ng" activity "$data/fmri1.nii.gz" --period 40 --window -5 --out "$work/map.nii.gz"
echo '{"Name": "broken", "RGBPoints": [0, 1, 1]' > "$work/broken.json"
echo "1 0 0" > "$work/short.txt"
expect_refusal "lao: missing T1" "no such file" "$ng" lao --volume "$work/absent.nii.gz" --out "$work/al.nii.gz"
expect_refusal "lao: truncated T1" "truncated" "$ng" lao --volume "$work/truncated.nii.gz" --out "$work/al.nii.gz"
expect_refusal "lao: 4D where a T1 is needed" "4D" "$ng" lao --volume "$data/fmri1.nii.gz" --out "$work/al.nii.gz"
expect_refusal "lao: broken transfer function" "broken.json" "$ng" lao --volume "$t1" --tf "$work/broken.json" --out "$work/al.nii.gz"
expect_refusal "lao: offset beyond radius" "offset < radius" "$ng" lao --volume "$t1" --offset-mm 20 --out "$work/al.nii.gz"
expect_refusal "lao: no rays" "rays" "$ng" lao --volume "$t1" --rays 0 --out "$work/al.nii.gz"
expect_refusal "lao: activity without AE output" "go together" "$ng" lao --volume "$t1" --activity "$t1" --out "$work/al.nii.gz"
expect_refusal "render: missing T1" "no such file" "$ng" render --t1 "$work/absent.nii.gz" --out "$work/r.png"
expect_refusal "render: truncated T1" "truncated" "$ng" render --t1 "$work/truncated.nii.gz" --out "$work/r.png"
expect_refusal "render: bad size" "WIDTHxHEIGHT" "$ng" render --t1 "$t1" --size 800by600 --out "$work/r.png"
expect_refusal "render: bad clip plane" "nx,ny,nz,d" "$ng" render --t1 "$t1" --clip 0,0,1 --out "$work/r.png"
expect_refusal "render: zero clip normal" "normal" "$ng" render --t1 "$t1" --clip 0,0,0,5 --out "$work/r.png"
expect_refusal "render: no rays" "rays" "$ng" render --t1 "$t1" --rays 0 --out "$work/r.png"
expect_refusal "render: activity with VTK's mapper" "--mapper glow" "$ng" render --t1 "$t1" --mapper vtk --activity "$t1" --out "$work/r.png"
expect_refusal "render: 4D activity" "4D" "$ng" render --t1 "$t1" --activity "$data/fmri1.nii.gz" --out "$work/r.png"
expect_refusal "lao: malformed matrix file" "short.txt" "$ng" lao --volume "$t1" --activity "$t1" --xfm "$work/short.txt" --out "$work/al.nii.gz" --out-ae "$work/ae.nii.gz"
expect_refusal "motion-correct: missing run" "no such file" "$ng" motion-correct "$work/absent.nii.gz" --out "$work/mc"
expect_refusal "motion-correct: truncated run" "truncated" "$ng" motion-correct "$work/truncated.nii.gz" --out "$work/mc"
expect_refusal "motion-correct: 3D where a run is needed" "needs a 4D run" "$ng" motion-correct "$t1" --out "$work/mc"
expect_refusal "motion-correct: reference out of range" "volumes 0..39" "$ng" motion-correct "$data/fmri1.nii.gz" --reference 40 --out "$work/mc"
expect_refusal "motion-correct: bad interpolation" "linear or sinc" "$ng" motion-correct "$data/fmri1.nii.gz" --interpolation cubic --out "$work/mc"
expect_refusal "motion-correct: no levels" "levels must be 1-4" "$ng" motion-correct "$data/fmri1.nii.gz" --levels 0 --out "$work/mc"
expect_refusal "coregister: missing EPI" "no such file" "$ng" coregister --moving "$work/absent.nii.gz" --fixed "$t1" --out "$work/x.txt"
expect_refusal "coregister: volume index beyond the run" "not 99" "$ng" coregister --moving "$data/fmri1.nii.gz,99" --fixed "$t1" --out "$work/x.txt"
expect_refusal "coregister: index not a number" "FILE,INDEX" "$ng" coregister --moving "$data/fmri1.nii.gz,first" --fixed "$t1" --out "$work/x.txt"
expect_refusal "coregister: 4D T1" "3D volume is needed" "$ng" coregister --moving "$data/fmri1.nii.gz" --fixed "$data/fmri2.nii.gz" --out "$work/x.txt"
expect_refusal "coregister: truncated T1" "truncated" "$ng" coregister --moving "$data/fmri1.nii.gz" --fixed "$work/truncated.nii.gz" --out "$work/x.txt"
expect_refusal "coregister: unknown start" "header, geometry or moments" "$ng" coregister --moving "$data/fmri1.nii.gz" --fixed "$t1" --init guess --out "$work/x.txt"
mkdir -p "$work/existing-session" && echo '{"event":"start"}' > "$work/existing-session/session.jsonl"
expect_refusal "receive: unknown source kind" "unknown kind 'http'" "$ng" receive --source http://scanner --record "$work/rx1"
expect_refusal "receive: missing watched folder" "no such folder" "$ng" receive --source "folder:$work/absent" --record "$work/rx2"
expect_refusal "receive: unknown folder option" "unknown option 'colour'" "$ng" receive --source "folder:$work?colour=red" --record "$work/rx3"
expect_refusal "receive: option not a number" "is not a number" "$ng" receive --source "folder:$work?gap_wait=soon" --record "$work/rx4"
expect_refusal "receive: replay of a missing file" "no such file" "$ng" receive --source "replay:$work/absent.nii.gz" --record "$work/rx5"
expect_refusal "receive: replay of a truncated file" "truncated" "$ng" receive --source "replay:$work/truncated.nii.gz" --record "$work/rx6"
expect_refusal "receive: IGTL host that is not an address" "must be an IPv4 address" "$ng" receive --source igtl://scanner.example:18944 --record "$work/rx7"
expect_refusal "receive: IGTL port out of range" "is not 0-65535" "$ng" receive --source igtl://127.0.0.1:70000 --record "$work/rx8"
expect_refusal "receive: a session folder that holds a session" "already holds a recorded session" "$ng" receive --source "replay:$data/fmri1.nii.gz" --record "$work/existing-session"
expect_refusal "send-igtl: nobody listening" "cannot connect" "$ng" send-igtl "$data/fmri1.nii.gz" --host 127.0.0.1 --port 9
expect_refusal "send-igtl: not NIfTI" "not a NIfTI-1 file" "$ng" send-igtl "$work/junk.nii" --port 18944
expect_refusal "session: without --headless" "only --headless" "$ng" session --source "replay:$data/fmri1.nii.gz" --t1 "$t1" --period 40 --out "$work/sess1"
expect_refusal "session: missing T1" "no such file" "$ng" session --headless --source "replay:$data/fmri1.nii.gz" --t1 "$work/absent.nii.gz" --period 40 --out "$work/sess2"
expect_refusal "session: 4D T1" "3D volume is needed" "$ng" session --headless --source "replay:$data/fmri1.nii.gz" --t1 "$data/fmri2.nii.gz" --period 40 --out "$work/sess3"
expect_refusal "session: bad source" "unknown kind" "$ng" session --headless --source "ftp:x" --t1 "$t1" --period 40 --out "$work/sess4"
expect_refusal "session: no period" "give the design as --period (blocks) or --events" "$ng" session --headless --source "replay:$data/fmri1.nii.gz" --t1 "$t1" --period 0 --out "$work/sess5"
expect_refusal "session: missing transfer function" "no such file" "$ng" session --headless --source "replay:$data/fmri1.nii.gz" --t1 "$t1" --period 40 --tf "$work/absent.json" --out "$work/sess6"
expect_refusal "session: no source" "are needed" "$ng" session --headless --t1 "$t1" --period 40 --out "$work/sess7"
expect_refusal "session: resume a folder that holds no session" "session_command.json" "$ng" session --headless --resume "$work/sess-none"
expect_refusal "session: resume with settings of its own" "excludes" "$ng" session --headless --resume "$work/existing-session" --t1 "$t1"
presets=$(cd "$(dirname "$0")/../../Resources/Presets" && pwd)
mkdir -p "$work/no-recording" &&
  printf '{"source":"replay:%s","t1":"%s","period_s":40,"window_s":80,"method":"cca","tr_s":0,"show_above":0,"fdr_q":0,"rest_first":false,"frames":"","each_map":false,"no_illumination":true,"tf":"%s","emission_tf":"%s"}\n' \
    "$data/fmri1.nii.gz" "$t1" "$presets/T1Brain.json" "$presets/EmissionRamp.json" > "$work/no-recording/session_command.json"
expect_refusal "session: resume a folder whose recording is gone" "no session.jsonl to resume" "$ng" session --headless --resume "$work/no-recording"
printf '{"event":"start"}\n{broken\n{"event":"volume","index":1,"file":"vol_000001.nii"}\n' > "$work/damaged.jsonl"
mkdir -p "$work/damaged/recording" && cp "$work/no-recording/session_command.json" "$work/damaged/" &&
  cp "$work/damaged.jsonl" "$work/damaged/recording/session.jsonl"
expect_refusal "session: resume a log damaged before its end" "not resumed" "$ng" session --headless --resume "$work/damaged"
[ -e "$work/x.txt" ] && { echo "FAIL: a refused co-registration wrote a matrix"; failures=$((failures + 1)); }
[ "$(cat "$work/existing-session/session.jsonl")" = '{"event":"start"}' ] || { echo "FAIL: an existing session was touched"; failures=$((failures + 1)); }
[ -e "$work/sim/run.nii.gz" ] && { echo "FAIL: a refused simulation left output behind"; failures=$((failures + 1)); }

echo "$passes passed, $failures failed"
[ $failures -eq 0 ]
