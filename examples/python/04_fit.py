"""Lab step 4: fit k_s, c_s and the guide friction f_c_s to the tracked release.

The track's rest offset and release instant are freed too: held at their start values they
bias the stiffness (about 216 N/m instead of 185 N/m on the sample)."""

from pathlib import Path

import quartercar

REPO = Path(__file__).resolve().parents[2]
START = {"m_s": 1.6, "m_u": 0.6, "k_s": 200.0, "c_s": 8.0, "k_t": 10000.0}

qc = quartercar.Client.from_env()
track = qc.upload_tracker(REPO / "tests/fixtures/tracker/sample_tracker_tab.txt", test="free",
                          tags={"lab": "step4"})
study = qc.fit(track["id"], model=START, free=["k_s", "c_s", "f_c_s", "offset", "t0"], wait=300)
fit = study["result"]["fit"]
units = {"k_s": "N/m", "c_s": "N·s/m", "f_c_s": "N", "offset": "m", "t0": "s"}
for name in fit["names"]:
    est = fit["estimates"][name]
    print(f"{name:6s} = {est['value']:9.3f} ± {est['std_error']:.3f} {units[name]}")
print(f"RMS residual {1000 * fit['rms_before_m']:.2f} mm -> {1000 * fit['rms_after_m']:.2f} mm "
      f"({fit['stop_reason']})")
choice = study["result"].get("model_choice")
if choice:
    print("model choice:", choice["verdict"])
print("fitted model run:", study["result"]["fitted_run"])
