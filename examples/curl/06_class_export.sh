#!/bin/sh
# Lab step 6 (instructors): the course summary and the export of every run, as CSV.
#
#   sh examples/curl/06_class_export.sh
#
# The course is QUARTERCAR_COURSE (its code, e.g. VD-101, or its id), else the first
# course the token's owner teaches. Writes course_summary.csv (one row per team and
# condition), course_export.csv (one row per run) and course_export.json in the current
# folder.
set -eu
. "$(dirname "$0")/common.sh"

echo ">> who am I"
request session.json "$API/session"
if [ "$(field session.json mode)" != class ]; then
    echo "this server has no accounts (personal mode): there is no course to export" >&2
    exit 1
fi
# The course's id, from the session's list of the caller's courses and roles.
course=$(python3 - session.json "${QUARTERCAR_COURSE:-}" <<'PY'
import json, sys

session = json.load(open(sys.argv[1], encoding="utf-8"))
wanted = sys.argv[2]
for c in session["courses"]:
    if (c["code"] == wanted or c["course_id"] == wanted) if wanted else c["role"] in ("instructor", "ta"):
        print(c["course_id"], c["code"], c["role"])
        break
PY
)
if [ -z "$course" ]; then
    echo "$(field session.json username) teaches no such course" >&2
    exit 1
fi
set -- $course
course_id=$1
echo "$(field session.json username) is $3 of $2"

echo ">> the class summary"
request course_summary.csv "$API/courses/$course_id/summary?format=csv"
head -n 1 course_summary.csv | cut -d, -f1-7
tail -n +2 course_summary.csv | cut -d, -f1-7
check_equal "$(head -n 1 course_summary.csv | cut -d, -f1-2 | tr -d '\r')" "team,test" "summary columns"

echo ">> the export of every run"
request course_export.csv "$API/courses/$course_id/export.csv"
check_equal "$(head -n 1 course_export.csv | cut -d, -f1-5 | tr -d '\r')" "id,name,team,author,kind" "export columns"
runs=$(python3 -c 'import csv, sys; print(sum(1 for _ in csv.reader(open(sys.argv[1], encoding="utf-8"))) - 1)' course_export.csv)
echo "$runs runs in the export"
# The CSV holds the same runs as the JSON export, one row each.
request course_export.json "$API/courses/$course_id/export.json"
check_equal "$runs" "$(python3 -c 'import json, sys; print(len(json.load(open(sys.argv[1]))))' course_export.json)" \
    "rows of the CSV (runs in the JSON export)"
echo "saved course_summary.csv, course_export.csv and course_export.json"
