#!/usr/bin/env bash
# Runs a command with its own Xvfb server. The server picks a free display itself
# (-displayfd), so parallel or back-to-back runs never race for a display number the way
# `xvfb-run -a` does; -noreset keeps it from resetting when its last client disconnects (a
# program that closes one window and opens the next would otherwise race the reset and get
# "bad X server connection"). Usage: with-xvfb.sh COMMAND [ARGS...]
set -euo pipefail
fifo=$(mktemp -u)
mkfifo "$fifo"
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp -noreset 3>"$fifo" 2>/dev/null &
server=$!
trap 'kill $server 2>/dev/null || true; wait $server 2>/dev/null || true; rm -f "$fifo"' EXIT
read -r -t 30 display <"$fifo" || { echo "with-xvfb: Xvfb did not start" >&2; exit 1; }
DISPLAY=":$display" "$@"
