#!/usr/bin/env bash
# The code conventions a reader can rely on, checked on the C++ sources of Logic/, Widgets/
# and Plugin/ (tests included):
#  1. the layout is the repository's .clang-format (clang-format --dry-run finds nothing);
#  2. no function is longer than 80 lines (universal-ctags spans, lambdas counted inside
#     the function that holds them).
# Usage: check_conventions.sh SOURCE_DIR [MAX_LINES]
set -uo pipefail
root=$1 max=${2:-80}
cd "$root" || exit 2
mapfile -t sources < <(find Logic Widgets Plugin -name '*.cxx' -o -name '*.h' | sort)
if [ ${#sources[@]} -eq 0 ]; then
  echo "FAIL: no C++ sources under $root"; exit 1
fi
failures=0

unformatted=$(clang-format --dry-run "${sources[@]}" 2>&1 | grep -o '^[^:]*:[0-9]*' | cut -d: -f1 | sort -u)
if [ -z "$unformatted" ]; then
  echo "ok:   ${#sources[@]} files follow .clang-format"
else
  echo "FAIL: not in the .clang-format layout (clang-format -i to fix):"; echo "$unformatted" | sed 's/^/  /'
  failures=$((failures + 1))
fi

long=$(ctags --fields=+ne -o - --languages=C++ --c++-kinds=f "${sources[@]}" |
  awk -F'\t' -v max="$max" '{ n = ""; e = ""
    for (i = 4; i <= NF; i++) { if ($i ~ /^line:/) n = substr($i, 6); if ($i ~ /^end:/) e = substr($i, 5) }
    if (n != "" && e != "" && e - n + 1 > max) print "  " e - n + 1 " lines: " $1 " (" $2 ":" n ")" }' | sort -rn)
spans=$(ctags --fields=+ne -o - --languages=C++ --c++-kinds=f "${sources[@]}" | grep -c 'end:')
if [ "$spans" -lt 100 ]; then
  echo "FAIL: ctags measured only $spans functions (is universal-ctags installed?)"; failures=$((failures + 1))
elif [ -z "$long" ]; then
  echo "ok:   none of $spans functions is over $max lines"
else
  echo "FAIL: functions over $max lines:"; echo "$long"; failures=$((failures + 1))
fi
[ $failures -eq 0 ]
