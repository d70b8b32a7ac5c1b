#!/bin/sh
# Lab step 3: compare the tracked release with the model and save the comparison plot.
#
#   sh examples/curl/03_compare.sh
#
# Uploads the repository's sample Tracker export (or finds it, if uploaded before),
# simulates the Table 1 bench released from the same height, compares the two on z_s and
# writes compare.json and compare.svg (the overlay with its residual panel) in the current
# folder.
set -eu
. "$(dirname "$0")/common.sh"

echo ">> the track"
request track.json -H 'content-type: text/plain' --data-binary "@$SAMPLE" \
    "$API/experiments?test=free&tag=lab:step3&filename=sample_tracker_tab.txt"
track=$(field track.json id)
echo "track run $track"

echo ">> the model of the bench, released from 0.55 m, at rest at 0.37 m"
request model.json -H 'content-type: application/json' \
    "$API/simulations?wait=30" --data-binary @- <<'JSON'
{
  "name": "model of the track",
  "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
  "excitation": {"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37},
  "duration_s": 3,
  "sample_rate_hz": 200,
  "tags": {"lab": "step3"}
}
JSON
check_equal "$(field model.json status)" succeeded "model run status"
model=$(field model.json id)
echo "model run $model"

echo ">> compare on z_s (the track is the reference: the first run)"
request compare.json -H 'content-type: application/json' "$API/compare" \
    --data "{\"runs\": [\"$track\", \"$model\"], \"channel\": \"z_s\", \"align\": \"auto\"}"
for quantity in frequency_hz damping_ratio amplitude_m; do
    echo "  $quantity: track $(field compare.json runs.1.differences.$quantity.reference)," \
        "model $(field compare.json runs.1.differences.$quantity.run)," \
        "relative difference $(field compare.json runs.1.differences.$quantity.rel)"
done
echo "  lag $(field compare.json runs.1.lag_s) s, RMSE $(field compare.json runs.1.metrics.rmse) m," \
    "R² $(field compare.json runs.1.metrics.r2)"
# The model of the paper's bench follows the synthetic sample closely: within 10 % in
# frequency and 20 % in damping, and explaining over 95 % of the track's variance.
check_between "$(field compare.json runs.1.differences.frequency_hz.rel)" -0.10 0.10 "relative frequency difference"
check_between "$(field compare.json runs.1.differences.damping_ratio.rel)" -0.20 0.20 "relative damping difference"
check_between "$(field compare.json runs.1.metrics.r2)" 0.95 1 "R² of the model against the track"
check_between "$(field compare.json runs.1.metrics.rmse)" 0 0.01 "RMSE [m]"

echo ">> the comparison plot"
request compare.svg "$API/compare/plot.svg?runs=$track,$model&channel=z_s&residuals=true"
check_equal "$(head -c 4 compare.svg)" "<svg" "plot format"
echo "saved compare.json and compare.svg"
