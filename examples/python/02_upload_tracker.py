"""Lab step 2: upload a Tracker export of the bench and print its analysis.

Usage: python 02_upload_tracker.py [TRACKER_FILE]
(default: the repository's shared sample, tests/fixtures/tracker/sample_tracker_tab.txt)
"""

import sys
from pathlib import Path

import quartercar

REPO = Path(__file__).resolve().parents[2]
path = Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "tests/fixtures/tracker/sample_tracker_tab.txt"

qc = quartercar.Client.from_env()
run = qc.upload_tracker(
    path,
    name="release, 1 kg load",
    test="free",
    load_kg=1,
    params={"m_s": 1.6, "m_u": 0.6, "k_s": 200.0, "c_s": 8.0, "k_t": 10000.0},
    tags={"lab": "step2"},
)
diag = run["diagnostics"]
free = run["analysis"]["z_s"]["free"]
print(f"{'found the same upload' if run['duplicate'] else 'stored'} run {run['id']} ({run['name']})")
print(f"read {diag['rows_kept']} rows, {diag['delimiter']}-separated, decimal '{diag['decimal_separator']}', "
      f"sprung track '{diag['sprung_track']}'")
for warning in diag.get("warnings", []):
    print("  note:", warning)
print(f"natural frequency  {free['natural_frequency_hz']:.3f} Hz  ({free['preferred_method']})")
print(f"damping ratio      {free['damping_ratio']:.3f}")
print(f"release amplitude  {free['initial_displacement_m']:.3f} m")
log = free.get("log_decrement") or {}
if log:
    print(f"log decrement      {log['logarithmic_decrement']:.3f} over {log['peaks_used']} peaks")
