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
name="contract.sh"
# shellcheck source=server.sh
. "$here/server.sh"
qc_binary "$repo" "${1:-}"
python="${PYTHON:-python3}"
seed="${SCHEMATHESIS_SEED:-1}"
max_time="${SCHEMATHESIS_MAX_TIME:-240}"
qc_workdir

echo "== contract: virtual environment"
"$python" -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    "schemathesis==4.32.5" "openapi-spec-validator==0.9.0"

qc_serve "$work/server.log" --database "$work/contract.db" --workers 1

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
