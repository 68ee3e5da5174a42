#!/usr/bin/env bash
# Security: no shell command is ever built from input, because none is built at all: the
# product's code (Logic, Widgets, Plugin; tests and scripts aside) calls no system(), popen()
# or exec*(), with one exception that starts no process and builds no command: `neuroglow
# study run` replaces itself (execv, same PID) with the Qt study window installed beside it,
# its path fixed and its arguments passed on as they are. Usage: no_shell_test.sh SOURCE_DIR
set -u
src=$1
hits=$(grep -rnE '(^|[^A-Za-z0-9_])(std::)?(system|popen|execl|execlp|execle|execv|execvp|execve|execvpe)[[:space:]]*\(' \
  "$src/Logic" "$src/Widgets" "$src/Plugin" --include=*.cxx --include=*.h | grep -v "/Testing/" |
  grep -v "^$src/Logic/CLI/StudyCommand.cxx:[0-9]*:  execv(window.c_str(), arguments.data());$")
if [ -z "$hits" ]; then
  echo "ok:   no system/popen/exec call in Logic, Widgets or Plugin"; echo "1 passed, 0 failed"
else
  echo "FAIL: a process is started from the product's code:"; echo "$hits"; echo "0 passed, 1 failed"; exit 1
fi
