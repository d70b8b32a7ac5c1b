"""Lab step 6 (instructors): the course summary and the export of every run.

The course is QUARTERCAR_COURSE (code or id), or the first course the token's owner
teaches. Writes course_export.csv.
"""

import os
import sys

import quartercar

qc = quartercar.Client.from_env()
me = qc.session()
if me["mode"] != "class":
    sys.exit("this server has no accounts (personal mode): there is no course to export")
course = os.environ.get("QUARTERCAR_COURSE")
if not course:
    teaching = [c for c in me["courses"] if c["role"] in ("instructor", "ta")]
    if not teaching:
        sys.exit(f"{me['username']} teaches no course")
    course = teaching[0]["code"]

summary = qc.course_summary(course)
print(f"course {course}: {len(summary['rows'])} summary rows")
for row in summary["rows"]:
    f = row["frequency_hz"]
    model = row.get("model_frequency_hz")
    flags = [name for name, on in row["flags"].items() if on]
    print(f"  {row['team']:12s} {row['test']:6s} k_s={row['k_s_n_m']} load={row['load_kg']} runs={row['runs']}: "
          + (f"f = {f['mean']:.3f} Hz" if f.get("mean") is not None else "f = -")
          + (f" (model {model:.3f} Hz)" if model else "")
          + (f"  [{', '.join(flags)}]" if flags else ""))
records = qc.course_export(course)
print(f"{len(records)} runs in the export")
with open("course_export.csv", "w", encoding="utf-8") as out:
    out.write(qc.course_export(course, format="csv"))
print("saved course_export.csv")
