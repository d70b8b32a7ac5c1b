#!/usr/bin/env bash
# Tests of the MATLAB/Octave client against the real server, in GNU Octave.
#
# Starts the quartercar binary (env QUARTERCAR_BIN, default
# target/debug/quartercar under the repository root) on a fresh class
# database in a temporary folder, on a free port of 127.0.0.1, with an
# instructor token made by `quartercar admin init`; then runs
# clients/matlab/tests/run_tests.m (once per HTTP transport that is
# available: Java, and curl), with a relay that loses its first answer
# (python3 clients/python/tests/losing_relay.py), and every script of
# examples/matlab/.
# Installs nothing: it says what is missing and exits 2.
# Exit status: 0 when everything passed, 1 on a failure, 2 when a tool is missing.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
name="ci.sh"
# shellcheck source=../../.ci/server.sh
. "$root/.ci/server.sh"
qc_binary "$root"
if ! command -v octave >/dev/null 2>&1; then
  echo "ci.sh: octave is not installed (Debian/Ubuntu: apt-get install octave)" >&2
  exit 2
fi
if ! command -v python3 >/dev/null 2>&1; then
  echo "ci.sh: python3 is not installed (it runs the relay of the lost-answer test)" >&2
  exit 2
fi

qc_workdir
relay_pid=""
trap 'if [ -n "$relay_pid" ]; then kill "$relay_pid" 2>/dev/null || true; fi; qc_stop; rm -rf "$work"' EXIT

# start_server NAME: a fresh class database $work/NAME.db with an instructor
# token, and the server on it; sets $url, $token and $server_pid.
start_server() {
  local db="$work/$1.db" init_out
  init_out="$("$bin" admin init --database "$db" --course CI101 \
    --title "Client tests" --instructor ci-instructor 2>&1)"
  token="$(printf '%s\n' "$init_out" | sed -n 's/^token: *\(qc_[A-Za-z0-9_-]*\).*$/\1/p' | head -n 1)"
  if [ -z "$token" ]; then
    echo "ci.sh: no token in the output of admin init:" >&2
    printf '%s\n' "$init_out" >&2
    exit 1
  fi
  qc_serve "$work/$1.log" --database "$db"
  export QUARTERCAR_URL="$url" QUARTERCAR_TOKEN="$token"
  echo "ci.sh: server at $url on a fresh database"
}

# start_relay: a relay to $url that loses its first answer (see
# clients/python/tests/losing_relay.py); sets $relay_url and $relay_pid.
start_relay() {
  local out="$work/relay-$transport.out"
  python3 "$root/clients/python/tests/losing_relay.py" "$url" > "$out" &
  relay_pid=$!
  for _ in $(seq 50); do
    relay_url="$(head -n 1 "$out")"
    [ -n "$relay_url" ] && return 0
    sleep 0.1
  done
  echo "ci.sh: the relay did not start" >&2
  exit 1
}

octave_run() {
  # Octave 7 prints a harmless "ignoring const execution_exception" line at
  # exit; the exit status is what counts.
  octave --no-gui --no-window-system --no-init-file --quiet --eval "$1"
}

status=0
transports="java"
if command -v curl >/dev/null 2>&1; then
  transports="java curl"
else
  echo "ci.sh: curl not found: the curl transport is not tested"
fi
for transport in $transports; do
  echo "== tests, HTTP via $transport"
  # each round on a fresh database: the tests expect their first upload of
  # a file to be new
  start_server "tests-$transport"
  start_relay
  if ! QUARTERCAR_HTTP="$transport" QUARTERCAR_RELAY_URL="$relay_url" octave_run \
      "addpath('$here/tests'); try; n = run_tests(); catch e; disp(e.message); n = 1; end; exit(n > 0)"; then
    status=1
  fi
  kill "$relay_pid" 2>/dev/null || true
  relay_pid=""
  qc_stop
done

echo "== examples"
start_server examples
plots="$work/plots"
mkdir -p "$plots"
for example in "$root"/examples/matlab/step*.m; do
  [ -e "$example" ] || continue
  name="$(basename "$example" .m)"
  echo "-- $name"
  if ! QUARTERCAR_PLOT_DIR="$plots" octave_run \
      "addpath('$here'); cd('$root/examples/matlab'); try; $name; catch e; disp(e.message); exit(1); end"; then
    echo "ci.sh: example $name failed" >&2
    status=1
  fi
done
if [ -n "$(ls -A "$plots" 2>/dev/null)" ]; then
  echo "plots written: $(ls "$plots" | tr '\n' ' ')"
fi

if [ "$status" -ne 0 ]; then
  echo "ci.sh: FAILED" >&2
else
  echo "ci.sh: all passed"
fi
exit "$status"
