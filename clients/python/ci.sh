#!/usr/bin/env bash
# Tests of the Python client against the real server, then every example script, the
# curl examples and the lab notebook.
#
#   bash clients/python/ci.sh [PATH_TO_QUARTERCAR_BINARY]
#
# The binary is the argument, else $QUARTERCAR_BIN, else target/debug/quartercar (what
# `cargo test` builds). Checks that the committed notebook has no outputs, makes a virtual
# environment in a temporary folder, installs the package with its test extra and pandas,
# numpy and tqdm (so those paths are tested too), runs pytest, then starts a server in
# class mode on a fresh database and runs examples/python/*.py against it, then
# examples/curl/*.sh (with curl and sh), then installs nbclient, ipykernel and matplotlib
# and executes examples/notebook/quarter_car_lab.ipynb. Exits non-zero when anything
# fails.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
name="ci.sh"
# shellcheck source=../../.ci/server.sh
. "$repo/.ci/server.sh"
qc_binary "$repo" "${1:-}"
python="${PYTHON:-python3}"
notebook="$repo/examples/notebook/quarter_car_lab.ipynb"
qc_workdir

echo "== notebook: committed without outputs"
"$python" "$repo/examples/notebook/run_notebook.py" --check-clean "$notebook"

echo "== python client: virtual environment"
"$python" -m venv "$work/venv"
py="$work/venv/bin/python"
"$py" -m pip install --quiet --disable-pip-version-check "$here[test]" pandas numpy tqdm

echo "== python client: tests"
(cd "$here" && QUARTERCAR_BIN="$bin" QUARTERCAR_TEST_FRAMES=1 "$py" -m pytest -q -p no:cacheprovider tests)

echo "== python client: examples"
db="$work/examples.db"
init_out="$("$bin" admin --database "$db" init --course LAB-EX --title "Examples" --instructor teacher)"
token="$(printf '%s\n' "$init_out" | grep -o 'qc_[0-9A-Za-z]*' | head -n 1)"
if [ -z "$token" ]; then
    echo "ci.sh: admin init printed no token" >&2
    exit 1
fi
qc_serve "$work/server.log" --database "$db" --workers 2
export QUARTERCAR_URL="$url" QUARTERCAR_TOKEN="$token"
passed=0
failed=0
# example NAME FOLDER COMMAND...: runs one example in FOLDER (where it writes its files),
# with at most 300 s, and counts it.
example() {
    local name="$1" folder="$2"
    shift 2
    echo "-- $name"
    mkdir -p "$folder"
    local start
    start=$(date +%s)
    if (cd "$folder" && timeout 300 "$@"); then
        echo "   ok ($(( $(date +%s) - start )) s)"
        passed=$((passed + 1))
    else
        echo "   FAILED: $name" >&2
        failed=$((failed + 1))
    fi
}
for script in "$repo"/examples/python/[0-9]*.py; do
    example "$(basename "$script")" "$work/out/python" "$py" "$script"
done

echo "== curl examples"
# The venv's python3 first on PATH: the scripts read JSON fields with python3, and this
# one starts faster than a version manager's shim.
for script in "$repo"/examples/curl/[0-9]*.sh; do
    example "curl/$(basename "$script")" "$work/out/curl" env PATH="$work/venv/bin:$PATH" sh "$script"
done

echo "== notebook"
# --no-compile: no .pyc files for the ~10 000 files these bring (mostly IPython's jedi);
# the kernel compiles what it imports.
"$py" -m pip install --quiet --disable-pip-version-check --no-compile nbclient ipykernel matplotlib
example "$(basename "$notebook")" "$work/out/notebook" \
    env QUARTERCAR_TRACKER_FILE="$repo/tests/fixtures/tracker/sample_tracker_tab.txt" \
    "$py" "$repo/examples/notebook/run_notebook.py" "$notebook" --cwd "$work/out/notebook"

echo "examples: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
