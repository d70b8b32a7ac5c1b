#!/bin/sh
# Lab step 5: sweep k_s and c_s over a scaled ISO 8608 class C road and print the
# comfort / road-holding table.
#
#   sh examples/curl/05_sweep.sh
#
# Writes sweep.json (the finished sweep) and sweep.csv (one row per grid point) in the
# current folder.
set -eu
. "$(dirname "$0")/common.sh"

echo ">> run the sweep: 3 springs x 3 dampers"
# base: the simulation every grid point starts from (a class C road at 2 m/s, its lengths
# scaled to the 1:10 bench); vary: the values of k_s [N/m] and c_s [N·s/m].
request sweep.json -H 'content-type: application/json' "$API/sweeps?wait=30" --data-binary @- <<'JSON'
{
  "base": {
    "params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
    "excitation": {"kind": "road", "class": "C", "speed_m_s": 2.0, "seed": 1, "length_scale": 0.1},
    "duration_s": 10,
    "sample_rate_hz": 200
  },
  "vary": {"k_s": [150, 200, 300], "c_s": [4, 8, 16]},
  "metrics": ["body_f_hz", "body_zeta", "a_s_wk_rms_m_s2", "travel_max_m", "tire_load_rms_ratio"]
}
JSON
sweep=$(field sweep.json id)
if [ "$(field sweep.json status)" != succeeded ]; then
    follow_job "$sweep"
fi

echo ">> the table"
request sweep.csv "$API/sweeps/$sweep?format=csv"
check_equal "$(head -n 1 sweep.csv | tr -d '\r')" \
    "k_s,c_s,body_f_hz,body_zeta,a_s_wk_rms_m_s2,travel_max_m,tire_load_rms_ratio" "columns"
check_equal "$(( $(wc -l < sweep.csv) - 1 ))" 9 "grid points"
awk -F, 'NR == 1 { printf "%8s %10s %10s %6s %10s %10s %10s\n", "k_s N/m", "c_s N·s/m", "f_body Hz", "zeta", "a_wk m/s²", "travel mm", "tire load"; next }
         { printf "%8.0f %10.1f %10.3f %6.3f %10.3f %10.2f %10.3f\n", $1, $2, $3, $4, $5, 1000 * $6, $7 }' sweep.csv
echo "comfort: lower a_wk (weighted body acceleration) is better;"
echo "road holding: lower tire load RMS ratio (dynamic / static) is better"

# What the table must show: the paper's bench (k_s 200, c_s 8) at 1.765 Hz; a stiffer
# spring raises the body frequency; at every spring, more damping holds the tire load
# steadier (better road holding) but passes more acceleration to the body (less comfort)
# on this road.
check_between "$(awk -F, '$1 == 200 && $2 == 8 { print $3 }' sweep.csv)" 1.76 1.77 "body frequency of the bench [Hz]"
# Row by row (the grid nests c_s inside k_s): $1 k_s, $2 c_s, $3 f_body, $5 a_wk, $7 tire load.
awk -F, 'NR > 2 && $1 == k_s && ($7 >= load || $5 <= acc) { bad = bad " k_s=" $1 ",c_s=" $2 }
         NR > 2 && $1 != k_s && $3 <= f { bad = bad " f_body(k_s=" $1 ")" }
         NR > 1 { k_s = $1; load = $7; acc = $5; f = $3 }
         END { if (bad) { print "CHECK FAILED: not monotonic at" bad > "/dev/stderr"; exit 1 } }' sweep.csv
echo "  ok: f_body rises with k_s; more c_s lowers the tire load ratio and raises a_wk"
echo "saved sweep.json and sweep.csv"
