#!/bin/sh
# Lab step 4: fit k_s, c_s and the guide friction f_c_s to the tracked release.
#
#   sh examples/curl/04_fit.sh
#
# A fit is a job: POST /fits queues it and answers 202 at once; the script follows the job
# until it is done, then reads the result. Writes fit.json (the finished fit) in the
# current folder.
set -eu
. "$(dirname "$0")/common.sh"

echo ">> the track"
request track.json -H 'content-type: text/plain' --data-binary "@$SAMPLE" \
    "$API/experiments?test=free&tag=lab:step4&filename=sample_tracker_tab.txt"
track=$(field track.json id)
echo "track run $track"

echo ">> start the fit"
# model: the start values (and the fixed ones) [kg, N/m, N·s/m]; free: what is fitted.
# Besides the bench's k_s [N/m], c_s [N·s/m] and f_c_s [N], the track's rest height
# (offset [m]) and the release instant (t0 [s]: the video does not start exactly when the
# body is let go) are fitted too; left at their first guesses they bias k_s and c_s.
request fit.json -H 'content-type: application/json' "$API/fits" --data-binary @- <<JSON
{
  "experiment": "$track",
  "model": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
  "free": ["k_s", "c_s", "f_c_s", "offset", "t0"]
}
JSON
fit=$(field fit.json id)
echo "fit $fit is $(field fit.json status)"

echo ">> follow its job"
follow_job "$(basename "$(field fit.json links.job)")"

echo ">> the result"
request fit.json "$API/fits/$fit"
check_equal "$(field fit.json status)" succeeded "fit status"
check_equal "$(field fit.json result.fit.converged)" true "converged"
echo "  k_s   = $(field fit.json result.fit.estimates.k_s.value) ± $(field fit.json result.fit.estimates.k_s.std_error) N/m"
echo "  c_s   = $(field fit.json result.fit.estimates.c_s.value) ± $(field fit.json result.fit.estimates.c_s.std_error) N·s/m"
echo "  f_c_s = $(field fit.json result.fit.estimates.f_c_s.value) ± $(field fit.json result.fit.estimates.f_c_s.std_error) N"
rms_before=$(field fit.json result.fit.rms_before_m)
rms_after=$(field fit.json result.fit.rms_after_m)
echo "  offset = $(field fit.json result.fit.estimates.offset.value) m, t0 = $(field fit.json result.fit.estimates.t0.value) s"
echo "  RMS residual $rms_before m -> $rms_after m ($(field fit.json result.fit.stop_reason))"
echo "  model choice: $(field fit.json result.model_choice.verdict)"
echo "  fitted model run: $(field fit.json result.fitted_run)"
# On the sample the fit follows the track to under 2 mm RMS (from about 11 mm at the
# start), with a softer spring than the nominal 200 N/m (about 185 N/m), about 7 N·s/m of
# damping and next to no friction; the rest height is the sample's 0.37 m.
check_between "$rms_after" 0 0.002 "RMS residual after the fit [m]"
check_between "$(field fit.json result.fit.estimates.k_s.value)" 175 195 "k_s [N/m]"
check_between "$(field fit.json result.fit.estimates.c_s.value)" 6 8 "c_s [N·s/m]"
check_between "$(field fit.json result.fit.estimates.f_c_s.value)" 0 0.2 "f_c_s [N]"
check_between "$(field fit.json result.fit.estimates.offset.value)" 0.365 0.375 "offset [m]"
echo "saved fit.json"
