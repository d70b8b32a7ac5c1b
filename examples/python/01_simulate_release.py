"""Lab step 1: simulate the paper's free-vibration (release) test of the Table 1 bench.

Saves release.png when matplotlib is installed, otherwise prints a summary.
Server and token from QUARTERCAR_URL and QUARTERCAR_TOKEN.
"""

import quartercar

BENCH = {"m_s": 1.6, "m_u": 0.6, "k_s": 200.0, "c_s": 8.0, "k_t": 10000.0}  # kg, kg, N/m, N·s/m, N/m

qc = quartercar.Client.from_env()
run = qc.simulate(
    name="release k_s=200",
    params=BENCH,
    # held 0.55 m high, at rest at 0.37 m (the paper's release test)
    excitation={"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37},
    duration_s=5,
    sample_rate_hz=200,
    tags={"lab": "step1"},
)
body = run["analysis"]["modal"]["body"]
free = run["analysis"]["z_s"]["free"]
print(f"run {run['id']}: {run['n_samples']} samples over {run['duration_s']} s")
print(f"model body mode: f_n = {body['f_natural_hz']:.3f} Hz, zeta = {body['damping_ratio']:.3f}")
print(f"from the simulated track: f_n = {free['natural_frequency_hz']:.3f} Hz, "
      f"zeta = {free['damping_ratio']:.3f}")

columns = qc.samples(run["id"], channels=["t", "z_s", "z_u"])
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    z_s = list(columns["z_s"])
    print(f"z_s from {z_s[0]:+.4f} m to {z_s[-1]:+.4f} m; min {min(z_s):+.4f} m, max {max(z_s):+.4f} m")
else:
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(columns["t"], columns["z_s"], label="z_s (body)")
    ax.plot(columns["t"], columns["z_u"], label="z_u (wheel)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("displacement from equilibrium [m]")
    ax.legend()
    fig.savefig("release.png", dpi=120)
    print("saved release.png")
