# Shared by the scripts that test against the real server (.ci/contract.sh and the
# clients' ci.sh): sourced, not run. It finds the binary, makes a temporary folder that
# is removed on exit with the server in it, and starts and stops that server.
#
# The caller sets `name` (how its messages begin) before using these.

# qc_binary REPO [PATH]: sets `bin`: PATH, else $QUARTERCAR_BIN, else
# target/debug/quartercar (what `cargo test` builds), relative to REPO. Exits 2 when
# there is no such executable.
qc_binary() {
    bin="${2:-${QUARTERCAR_BIN:-target/debug/quartercar}}"
    case "$bin" in /*) ;; *) bin="$1/$bin" ;; esac
    if [ ! -x "$bin" ]; then
        echo "$name: no quartercar binary at $bin (run cargo build, or pass its path)" >&2
        exit 2
    fi
}

# qc_workdir: sets `work`, a fresh temporary folder removed on exit, after the server
# (if one is running) is stopped.
qc_workdir() {
    work="$(mktemp -d)"
    server_pid=""
    trap 'qc_stop; rm -rf "$work"' EXIT
}

# qc_serve LOG ARGS...: starts `quartercar serve --bind 127.0.0.1:0 ARGS...` with its
# output in LOG and waits until it answers /healthz (at most 10 s); sets `url` and
# `server_pid`. Exits 1, showing the log, when it exits or does not answer.
qc_serve() {
    local log="$1"
    shift
    # Port 0: the server picks a free port and says which in its first line.
    "$bin" serve --bind 127.0.0.1:0 "$@" >"$log" 2>&1 &
    server_pid=$!
    url=""
    for _ in $(seq 1 100); do
        url="$(sed -n 's/^listening on \(http:\/\/[0-9.:]*\).*$/\1/p' "$log" | head -n 1)"
        if [ -n "$url" ] && "$bin" health --url "$url/healthz" >/dev/null 2>&1; then
            return 0
        fi
        if ! kill -0 "$server_pid" 2>/dev/null; then
            echo "$name: the server exited:" >&2
            cat "$log" >&2
            exit 1
        fi
        url=""
        sleep 0.1
    done
    echo "$name: the server did not answer within 10 s:" >&2
    cat "$log" >&2
    exit 1
}

# qc_stop: stops the server qc_serve started, if any.
qc_stop() {
    if [ -n "$server_pid" ]; then
        kill "$server_pid" 2>/dev/null || true
        wait "$server_pid" 2>/dev/null || true
        server_pid=""
    fi
}
