#!/bin/sh
# Lab step 1: simulate the paper's free-vibration (release) test of the Table 1 bench and
# save its plot.
#
#   sh examples/curl/01_simulate_release.sh
#
# Writes, in the current folder: release.json (the run with its analysis), release.csv
# (t, z_s, z_u [s, m]) and release.svg (the plot of z_s). Server and token from
# QUARTERCAR_URL and QUARTERCAR_TOKEN.
set -eu
. "$(dirname "$0")/common.sh"

echo ">> simulate the release test"
# Masses [kg], stiffnesses [N/m], damping [N·s/m]; held 0.55 m high, at rest at 0.37 m.
# wait=30: the server holds the answer up to 30 s, so it comes back finished (201).
request release.json -H 'content-type: application/json' \
    "$API/simulations?wait=30" --data-binary @- <<'JSON'
{
  "name": "release k_s=200",
  "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
  "excitation": {"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37},
  "duration_s": 5,
  "sample_rate_hz": 200,
  "tags": {"lab": "step1"}
}
JSON
run=$(field release.json id)
if [ "$(field release.json status)" != succeeded ]; then
    # A busy server answers 202 before the run is done: follow its job, then read it again.
    follow_job "$(field release.json job.id)"
    request release.json "$API/runs/$run"
fi
check_equal "$(field release.json status)" succeeded "run status"

f_model=$(field release.json analysis.modal.body.f_natural_hz)
zeta_model=$(field release.json analysis.modal.body.damping_ratio)
f_track=$(field release.json analysis.z_s.free.natural_frequency_hz)
zeta_track=$(field release.json analysis.z_s.free.damping_ratio)
echo "run $run: $(field release.json n_samples) samples over $(field release.json duration_s) s"
echo "model body mode:        f_n = $f_model Hz, zeta = $zeta_model"
echo "from the simulated z_s: f_n = $f_track Hz, zeta = $zeta_track"
# The paper's bench: undamped body mode 1.76 Hz; the analysis of the simulated track
# must find the model's own mode again.
check_between "$(field release.json analysis.modal.body.f_undamped_hz)" 1.755 1.768 "undamped body frequency [Hz]"
check_between "$f_track" "$(awk -v f="$f_model" 'BEGIN { print 0.99 * f }')" \
    "$(awk -v f="$f_model" 'BEGIN { print 1.01 * f }')" "analysed natural frequency [Hz]"
check_between "$zeta_track" 0.20 0.235 "analysed damping ratio"

echo ">> samples and plot"
request release.csv "$API/runs/$run/samples?channels=t,z_s,z_u&format=csv"
check_equal "$(head -n 1 release.csv | tr -d '\r')" "t,z_s,z_u" "CSV header"
check_equal "$(( $(wc -l < release.csv) - 1 ))" "$(field release.json n_samples)" "CSV rows"
request release.svg "$API/runs/$run/plot.svg?channel=z_s"
check_equal "$(head -c 4 release.svg)" "<svg" "plot format"
echo "saved release.json, release.csv and release.svg"
