#!/usr/bin/env bash
# The Logic tests under AddressSanitizer and UndefinedBehaviorSanitizer: a build of its own
# (Logic and its tests only, -fsanitize=address,undefined, any UB report fatal), then every
# Logic test program (the GL mapper's aside: Mesa's llvmpipe is not instrumented and its
# allocations swamp the leak report). Prints each program's result and writes the summary to
# OUT/sanitizers.txt. SANITIZE_PROGRAMS (e.g. "NeuroGlowCoreTests NeuroGlowIntakeTests")
# builds and runs only those: the short form CI runs (see Testing/CMakeLists.txt).
# Usage: sanitizers.sh [BUILD_DIR] [OUT_DIR]
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/sanitizers}
out=${2:-$root/Testing/Reliability}
data=${NEUROGLOW_DATA:-$HOME/.cache/neuroglow/data}
# -O1 -g1 (line tables, enough for the reports' stack traces), as ASan's authors advise: the
# ITK-heavy files compile in half the time of -O2 -g (49 s against 96 s for ItkNifti.cxx).
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g1 -DNDEBUG"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=None -DNEUROGLOW_BUILD_PLUGIN=OFF \
  -DNEUROGLOW_DATA_DIR="$data" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null || exit 1
programs=(NeuroGlowCoreTests NeuroGlowActivityTests NeuroGlowIlluminationTests NeuroGlowLightingTests
  NeuroGlowRegistrationTests NeuroGlowSimulationTests NeuroGlowIntakeTests NeuroGlowSessionTests)
if [ -n "${SANITIZE_PROGRAMS:-}" ]; then
  read -r -a programs <<< "$SANITIZE_PROGRAMS"
fi
cmake --build "$build" -j2 --target "${programs[@]}" >/dev/null || { echo "FAIL: sanitizer build"; exit 1; }
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=0
export LSAN_OPTIONS=suppressions=$root/Testing/Reliability/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
mkdir -p "$out"
summary="$out/sanitizers.txt"
echo "ASan + UBSan, $(date -u +%Y-%m-%d), $(uname -m), $(nproc) cores, g++ $(g++ -dumpversion)${SANITIZE_PROGRAMS:+, short form}" > "$summary"
failures=0
for p in "${programs[@]}"; do
  exe=$(find "$build/Logic" -name "$p" -type f -executable | head -1)
  start=$(date +%s)
  if "$exe" --gtest_brief=1 > "$build/$p.log" 2>&1; then
    tests=$(grep -o "[0-9]* tests\? from [0-9]* test suites\? ran" "$build/$p.log" | head -1)
    line="ok:   $p: $tests, no ASan/UBSan report ($(( $(date +%s) - start )) s)"
  else
    line="FAIL: $p: $(grep -m1 -E "ERROR: (Address|Leak)Sanitizer|runtime error|FAILED" "$build/$p.log")"
    failures=$((failures + 1))
  fi
  echo "$line"; echo "$line" >> "$summary"
done
echo "$(( ${#programs[@]} - failures )) passed, $failures failed" | tee -a "$summary"
[ $failures -eq 0 ]
