#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan; Testing/Fuzz/CMakeLists.txt), seeds each
# corpus from the real data (and from the product's own IGTL encoder and recorder for what is
# not a file of its own), then fuzzes each target for SECONDS. The corpora stay in the build
# folder, so a later run goes on from there. A crash, a sanitizer report, an exception other
# than InputError, a hang (> 10 s per input) or > 2 GB of memory fails the run; the input is
# kept as BUILD/findings/TARGET-*. Every finding, once fixed, is kept in Regressions/ (run
# first, each time) and has a gtest next to the code it found. Writes the per-target summary to SUMMARY (one line each).
# FUZZ_SEED fixes libFuzzer's random seed (CI does: a rerun repeats its inputs).
# Usage: fuzz.sh [SECONDS per target, default 60] [BUILD_DIR] [SUMMARY]
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
seconds=${1:-60}
build=${2:-$root/build/fuzz}
summary=${3:-$build/fuzz-summary.txt}
data=${NEUROGLOW_DATA:-$HOME/.cache/neuroglow/data}

CC=clang CXX=clang++ cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null || exit 1
cmake --build "$build" -j2 >/dev/null || { echo "FAIL: fuzz build"; exit 1; }

corpus=$build/corpus
seeds=$build/seeds
mkdir -p "$build/findings" "$seeds"
for t in nifti dicom igtl tf session; do mkdir -p "$corpus/$t"; done
"$build/MakeFuzzSeeds" "$data/fmri1.nii.gz" "$seeds" || { echo "FAIL: seeds"; exit 1; }
cp "$data/anatomical.nii" "$data/functional.nii" "$data/fmri1.nii.gz" "$seeds"/nifti/* "$corpus/nifti/"
cp "$data"/MR_small*.dcm "$data/axasc35.dcm" "$corpus/dicom/"
[ -f "$seeds/enhanced.dcm" ] || { zcat "$data/philips_mprage.dcm.gz" > "$seeds/philips.dcm" &&
  /usr/bin/python3 "$here/shrink_enhanced_dicom.py" "$seeds/philips.dcm" "$seeds/enhanced.dcm" && rm "$seeds/philips.dcm"; }
cp "$seeds/enhanced.dcm" "$corpus/dicom/"
cp "$seeds"/igtl/* "$corpus/igtl/"
cp "$root"/Resources/Presets/*.json "$corpus/tf/"
cp "$seeds"/session/* "$corpus/session/"

# Hostile inputs are allowed to ask for memory; the product refuses them before allocating.
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0:abort_on_error=0
export LSAN_OPTIONS=suppressions=$root/Testing/Reliability/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
echo "libFuzzer (clang $(clang -dumpversion)), ASan + UBSan, $(date -u +%Y-%m-%d), $(nproc) cores, $seconds s per target, seed ${FUZZ_SEED:-random}" > "$summary"
failures=0
run() { # TARGET CORPUS
  local target=$1 dir=$2 log=$build/$1.log
  # First every finding kept in Regressions/CORPUS (each fixed, each also a gtest), once.
  local kept=("$here/Regressions/$dir"/*)
  if [ -e "${kept[0]}" ] && ! "$build/$target" "${kept[@]}" > "$build/$target-regressions.log" 2>&1; then
    line="FAIL: $target: a kept finding fails again (see $build/$target-regressions.log)"
    failures=$((failures + 1)); echo "$line"; echo "$line" >> "$summary"; return
  fi
  "$build/$target" "$corpus/$dir" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 ${FUZZ_SEED:+-seed=$FUZZ_SEED} \
    -artifact_prefix="$build/findings/$target-" -print_final_stats=1 > "$log" 2>&1
  local rc=$? done_line execs cov
  done_line=$(grep -E "^#[0-9]+.*(DONE|pulse|NEW|REDUCE|INITED)" "$log" | tail -1)
  execs=$(grep -o "stat::number_of_executed_units: *[0-9]*" "$log" | grep -o "[0-9]*$")
  cov=$(echo "$done_line" | grep -o "cov: [0-9]* ft: [0-9]* corp: [0-9]*/[0-9]*[a-zA-Z]*")
  if [ $rc -eq 0 ]; then
    line="ok:   $target: ${execs:-?} inputs in $seconds s, $cov, no finding"
  else
    line="FAIL: $target: $(grep -m1 -E "ERROR: |runtime error|terminate called|==[0-9]+== ?ERROR|Timeout|out-of-memory" "$log") (see $log)"
    failures=$((failures + 1))
  fi
  echo "$line"; echo "$line" >> "$summary"
}
# FUZZ_TARGETS (e.g. "FuzzNifti FuzzDicom") runs only those.
ran=0
for pair in FuzzNifti:nifti FuzzDicom:dicom FuzzIgtlMessage:igtl FuzzTransferFunction:tf FuzzSessionLog:session; do
  target=${pair%%:*}
  if [ -z "${FUZZ_TARGETS:-}" ] || [[ " $FUZZ_TARGETS " == *" $target "* ]]; then
    run "$target" "${pair#*:}"
    ran=$((ran + 1))
  fi
done
if [ $ran -eq 0 ]; then
  echo "FAIL: FUZZ_TARGETS ($FUZZ_TARGETS) names none of the targets" | tee -a "$summary"; exit 1
fi
echo "$(( ran - failures )) passed, $failures failed" | tee -a "$summary"
[ $failures -eq 0 ]
