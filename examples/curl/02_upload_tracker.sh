#!/bin/sh
# Lab step 2: upload a Tracker export of the bench, both ways the server takes it, and
# read its analysis.
#
#   sh examples/curl/02_upload_tracker.sh [TRACKER_FILE]
#
# TRACKER_FILE defaults to the repository's synthetic sample
# (tests/fixtures/tracker/sample_tracker_tab.txt), whose values are then checked.
# Writes upload.json and upload_form.json (the stored run, with the analysis and how the
# file was read) and track.csv (t, z_s [s, m]) in the current folder.
set -eu
. "$(dirname "$0")/common.sh"
file="${1:-$SAMPLE}"

echo ">> upload $file as a raw text/plain body, its metadata as query parameters"
# test=free: released and left to decay; load_kg [kg]; the bench as measured: m_s, m_u
# [kg], k_s, k_t [N/m], c_s [N·s/m]; tag=KEY:VALUE, repeatable.
request upload.json -H 'content-type: text/plain' --data-binary "@$file" \
    "$API/experiments?name=release,+1+kg+load&test=free&load_kg=1&m_s=1.6&m_u=0.6&k_s=200&c_s=8&k_t=10000&tag=lab:step2&filename=$(basename "$file")"
run=$(field upload.json id)
echo "run $run ($(field upload.json name)); the same file uploaded before: $(field upload.json duplicate)"
echo "read $(field upload.json diagnostics.rows_kept) rows, $(field upload.json diagnostics.delimiter)-separated," \
    "decimal '$(field upload.json diagnostics.decimal_separator)', sprung track '$(field upload.json diagnostics.sprung_track)'"
echo "notes: $(field upload.json diagnostics.warnings)"

echo ">> the same file as a multipart form: a 'file' part and a JSON 'metadata' part"
# The same bytes read the same way by the same owner are the same upload: the server
# answers the stored run (200, duplicate true) instead of storing it twice.
request upload_form.json -F "file=@$file" -F 'metadata={
    "name": "release, 1 kg load", "test": "free", "load_kg": 1,
    "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
    "tags": {"lab": "step2"}}' \
    "$API/experiments"
check_equal "$(field upload_form.json id)" "$run" "run of the multipart upload"
check_equal "$(field upload_form.json duplicate)" true "found as the same upload"

echo ">> its analysis"
request upload.json "$API/runs/$run"
f=$(field upload.json analysis.z_s.free.natural_frequency_hz)
zeta=$(field upload.json analysis.z_s.free.damping_ratio)
echo "natural frequency  $f Hz ($(field upload.json analysis.z_s.free.preferred_method))"
echo "damping ratio      $zeta"
echo "release amplitude  $(field upload.json analysis.z_s.free.initial_displacement_m) m"
echo "log decrement      $(field upload.json analysis.z_s.free.log_decrement.logarithmic_decrement)"
if [ "$file" = "$SAMPLE" ]; then
    # The sample: 181 frames at 60 fps of a release from 0.55 m that decays to 0.37 m, at
    # about 1.70 Hz with a damping ratio near 0.20, on which the three methods (log
    # decrement, spectral peak, damped-sine fit) agree.
    check_equal "$(field upload.json analysis.z_s.free.agreement.agree)" true "the analysis methods agree"
    check_equal "$(field upload.json n_samples)" 181 "frames"
    check_between "$(field upload.json sample_rate_hz)" 59.9 60.1 "frame rate [1/s]"
    check_between "$f" 1.65 1.75 "natural frequency [Hz]"
    check_between "$zeta" 0.17 0.23 "damping ratio"
    check_between "$(field upload.json analysis.z_s.free.initial_displacement_m)" 0.17 0.19 "release amplitude [m]"
fi

request track.csv "$API/runs/$run/samples?channels=t,z_s&format=csv"
echo "saved upload.json, upload_form.json and track.csv ($(( $(wc -l < track.csv) - 1 )) rows)"
