#!/usr/bin/env bash
# Starts a pvserver on a free loopback port (PROCESSES > 1: under mpiexec), each with an Xvfb
# of its own, then runs a client against it and stops the server, whatever the client did.
# Usage: client_server_test.sh PROCESSES CLIENT [ARGS...]   (CLIENT's last argument becomes the port)
# The client runs as `CLIENT ARGS... PORT PROCESSES` with the server's output in the file
# $NEUROGLOW_SERVER_LOG, or, when CLIENT is "gui", the caller's command with
# NEUROGLOW_SERVER_URL=cs://localhost:PORT in its environment.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
processes=$1
shift
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
log=$(mktemp)
if [ "$processes" -gt 1 ]; then
  # --oversubscribe: this machine may have fewer cores than ranks; root in CI containers.
  server=(mpiexec --allow-run-as-root --oversubscribe -np "$processes" pvserver)
else
  server=(pvserver)
fi
setsid "$here/../Scripts/with-xvfb.sh" "${server[@]}" --server-port="$port" >"$log" 2>&1 &
pid=$!
trap 'kill -- -$pid 2>/dev/null; sleep 1; kill -9 -- -$pid 2>/dev/null; wait $pid 2>/dev/null; rm -f "$log"' EXIT
for _ in $(seq 120); do
  grep -q "Accepting connection" "$log" && break
  kill -0 $pid 2>/dev/null || { echo "client_server_test: pvserver did not start:"; cat "$log"; exit 1; }
  sleep 0.5
done
grep -q "Accepting connection" "$log" || { echo "client_server_test: pvserver not listening after 60 s"; cat "$log"; exit 1; }
if [ "$1" = gui ]; then
  shift
  NEUROGLOW_SERVER_URL="cs://localhost:$port" "$@"
else
  NEUROGLOW_SERVER_LOG="$log" "$here/../Scripts/with-xvfb.sh" "$@" "$port" "$processes"
fi
rc=$?
echo "client_server_test: server output (last lines):"
tail -n 15 "$log"
exit $rc
