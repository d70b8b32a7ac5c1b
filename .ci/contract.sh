#!/usr/bin/env bash
# The API contract against the real server: the served OpenAPI document is validated
# (openapi-spec-validator), then schemathesis generates requests from it and checks every
# answer (status documented, content type, headers, body schema, no 5xx, invalid data
# refused), with a fixed seed and a time bound.
#
#   bash .ci/contract.sh [PATH_TO_QUARTERCAR_BINARY]
#
# The binary is the argument, else $QUARTERCAR_BIN, else target/debug/quartercar (what
# `cargo test` builds). The server runs in personal mode on a fresh database.
#
# Exclusions, each with its reason:
# - `positive_data_acceptance` (ST202, "schema-valid request rejected"): the server refuses
#   requests that a JSON Schema cannot describe as invalid: an `experiment` or run id must
#   name a stored run, `runs` must name 2–8 of them, bounds must lie inside a parameter's
#   range, a sweep's grid must fit its work cap, a physical parameter must be finite and
#   positive where the model needs it. Those requests are answered 404/409/422 with a
#   problem naming the field, which is the contract; the other checks still hold for them.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/.." && pwd)"
bin="${1:-${QUARTERCAR_BIN:-target/debug/quartercar}}"
case "$bin" in /*) ;; *) bin="$repo/$bin" ;; esac
if [ ! -x "$bin" ]; then
    echo "contract.sh: no quartercar binary at $bin (run cargo build, or pass its path)" >&2
    exit 2
fi
python="${PYTHON:-python3}"
seed="${SCHEMATHESIS_SEED:-1}"
max_time="${SCHEMATHESIS_MAX_TIME:-240}"

work="$(mktemp -d)"
server_pid=""
cleanup() {
    if [ -n "$server_pid" ]; then
        kill "$server_pid" 2>/dev/null || true
        wait "$server_pid" 2>/dev/null || true
    fi
    rm -rf "$work"
}
trap cleanup EXIT

echo "== contract: virtual environment"
"$python" -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    "schemathesis==4.32.5" "openapi-spec-validator==0.9.0"

"$bin" serve --database "$work/contract.db" --bind 127.0.0.1:0 --workers 1 \
    >"$work/server.log" 2>&1 &
server_pid=$!
url=""
for _ in $(seq 1 100); do
    url="$(sed -n 's/.*listening on \(http:[^ ]*\).*/\1/p' "$work/server.log" | head -n 1)"
    [ -n "$url" ] && break
    sleep 0.1
done
if [ -z "$url" ]; then
    echo "contract.sh: the server did not start:" >&2
    cat "$work/server.log" >&2
    exit 1
fi

echo "== contract: the served OpenAPI document is valid"
"$work/venv/bin/python" - "$url/api/v1/openapi.json" <<'PY'
import json, sys, urllib.request
from openapi_spec_validator import validate
with urllib.request.urlopen(sys.argv[1]) as r:
    doc = json.load(r)
validate(doc)
print(f"valid OpenAPI {doc['openapi']}: {len(doc['paths'])} paths")
PY

echo "== contract: schemathesis (seed $seed, at most $max_time s)"
"$work/venv/bin/st" run "$url/api/v1/openapi.json" \
    --checks all --exclude-checks positive_data_acceptance \
    --seed "$seed" --max-examples 100 --max-time "$max_time" --workers 2 \
    --phases examples,coverage,fuzzing --no-color
