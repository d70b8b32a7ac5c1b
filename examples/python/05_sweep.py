"""Lab step 5: sweep k_s and c_s over a scaled ISO 8608 class C road and print the
comfort / road-holding table."""

import quartercar

BENCH = {"m_s": 1.6, "m_u": 0.6, "k_s": 200.0, "c_s": 8.0, "k_t": 10000.0}

qc = quartercar.Client.from_env()
study = qc.sweep(
    base={
        "params": BENCH,
        "excitation": {"kind": "road", "class": "C", "speed_m_s": 2.0, "seed": 1, "length_scale": 0.1},
        "duration_s": 10,
        "sample_rate_hz": 200,
    },
    vary={"k_s": [150, 200, 300], "c_s": [4, 8, 16]},
    metrics=["body_f_hz", "body_zeta", "a_s_wk_rms_m_s2", "travel_max_m", "tire_load_rms_ratio"],
)
print(f"{'k_s N/m':>8} {'c_s N·s/m':>10} {'f_body Hz':>10} {'zeta':>6} {'a_wk m/s²':>10} "
      f"{'travel mm':>10} {'tire load':>10}")
for row in quartercar.sweep_rows(study):
    print(f"{row['k_s']:8.0f} {row['c_s']:10.1f} {row['body_f_hz']:10.3f} {row['body_zeta']:6.3f} "
          f"{row['a_s_wk_rms_m_s2']:10.3f} {1000 * row['travel_max_m']:10.2f} {row['tire_load_rms_ratio']:10.3f}")
print("comfort: lower a_wk (weighted body acceleration) is better;")
print("road holding: lower tire load RMS ratio (dynamic / static) is better")
