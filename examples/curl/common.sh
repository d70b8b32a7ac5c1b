# Helpers shared by the lab's curl scripts (sourced by each of them, not run on its own).
#
#   QUARTERCAR_URL    the server (default http://127.0.0.1:8080)
#   QUARTERCAR_TOKEN  your API token (class mode; leave it unset on a personal server)
#
# Needs curl 7.76 or newer (for --fail-with-body) and python3 (only to read fields of the
# JSON answers; nothing beyond its standard library).

QUARTERCAR_URL="${QUARTERCAR_URL:-http://127.0.0.1:8080}"
QUARTERCAR_URL="${QUARTERCAR_URL%/}"
API="$QUARTERCAR_URL/api/v1"

# request OUTFILE CURL_ARGUMENTS...
#   One curl request with the token as a bearer header, its answer saved in OUTFILE.
#   A status of 400 or more shows the server's problem document and stops the script.
request() {
    request_out=$1
    shift
    if [ -n "${QUARTERCAR_TOKEN:-}" ]; then
        set -- -H "Authorization: Bearer $QUARTERCAR_TOKEN" "$@"
    fi
    rm -f "$request_out"
    if ! curl --silent --show-error --fail-with-body -o "$request_out" "$@"; then
        if [ -s "$request_out" ]; then
            echo "the request failed; the server answered:" >&2
            cat "$request_out" >&2
            echo >&2
        else
            echo "the request failed without an answer of the server ($QUARTERCAR_URL)" >&2
        fi
        exit 1
    fi
}

# field FILE PATH
#   Prints one field of a JSON file, by its dotted path: `field run.json analysis.z_s.free`
#   (list items by their index: `runs.1.name`). Strings are printed as they are, anything
#   else as JSON (numbers, true/false, objects); `null` also when a part of the path is
#   null (an analysis the file did not allow, for example).
field() {
    python3 - "$1" "$2" <<'PY'
import json, sys

value = json.load(open(sys.argv[1], encoding="utf-8"))
for key in sys.argv[2].split("."):
    if value is None:
        break
    try:
        value = value[int(key)] if isinstance(value, list) else value[key]
    except (KeyError, IndexError, ValueError, TypeError):
        sys.exit(f"{sys.argv[1]} has no field {sys.argv[2]}")
print(value if isinstance(value, str) else json.dumps(value))
PY
}

# check_between VALUE LOW HIGH WHAT
#   Stops the script unless LOW <= VALUE <= HIGH (numbers).
check_between() {
    if awk -v v="$1" -v lo="$2" -v hi="$3" 'BEGIN { exit !(v + 0 == v && v >= lo && v <= hi) }'; then
        echo "  ok: $4 = $1 (expected $2 to $3)"
    else
        echo "CHECK FAILED: $4 = $1, expected $2 to $3" >&2
        exit 1
    fi
}

# check_equal VALUE EXPECTED WHAT
#   Stops the script unless VALUE is EXPECTED (compared as text).
check_equal() {
    if [ "$1" = "$2" ]; then
        echo "  ok: $3 = $1"
    else
        echo "CHECK FAILED: $3 = $1, expected $2" >&2
        exit 1
    fi
}

# follow_job JOB_ID [TIMEOUT_S]
#   Polls GET /api/v1/jobs/JOB_ID once a second, printing its progress, until the job
#   ends (default: at most 300 s). Stops the script unless it succeeded.
follow_job() {
    job_id=$1
    job_deadline=$(( $(date +%s) + ${2:-300} ))
    while :; do
        request job.json "$API/jobs/$job_id"
        job_status=$(field job.json status)
        echo "  job $job_id: $job_status, progress $(field job.json progress)"
        case "$job_status" in
            succeeded) return 0 ;;
            failed | cancelled)
                echo "the job ended $job_status: $(field job.json error)" >&2
                exit 1
                ;;
        esac
        if [ "$(date +%s)" -ge "$job_deadline" ]; then
            echo "the job is still $job_status; giving up" >&2
            exit 1
        fi
        sleep 1
    done
}

# The Tracker export the lab steps upload: the first argument of the script, else the
# synthetic sample that ships with the repository.
SAMPLE="$(cd "$(dirname "$0")/../.." && pwd)/tests/fixtures/tracker/sample_tracker_tab.txt"
