"""Lab step 3: compare the tracked release with the model and save the plot (compare.svg)."""

from pathlib import Path

import quartercar

REPO = Path(__file__).resolve().parents[2]
BENCH = {"m_s": 1.6, "m_u": 0.6, "k_s": 200.0, "c_s": 8.0, "k_t": 10000.0}

qc = quartercar.Client.from_env()
track = qc.upload_tracker(REPO / "tests/fixtures/tracker/sample_tracker_tab.txt", test="free",
                          tags={"lab": "step3"})
model = qc.simulate(name="model of the track", params=BENCH,
                    excitation={"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37},
                    duration_s=3, sample_rate_hz=200, tags={"lab": "step3"})

result = qc.compare([track["id"], model["id"]], channel="z_s")
for other in result["runs"][1:]:
    d = other["differences"]
    print(f"{other['name']}: lag {other['lag_s']:+.3f} s")
    for quantity in ("frequency_hz", "damping_ratio", "amplitude_m"):
        q = d[quantity]
        print(f"  {quantity:14s} track {q['reference']:.4f}  model {q['run']:.4f}  ({100 * q['rel']:+.1f} %)")
    if other.get("metrics"):
        print("  residuals:", {k: round(v, 5) for k, v in other["metrics"].items() if isinstance(v, float)})
path = qc.plot([track["id"], model["id"]], "compare.svg", format="svg")
print(f"saved {path}")
