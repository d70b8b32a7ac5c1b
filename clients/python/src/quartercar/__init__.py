"""Python client of quartercar, the results server of a 1:10 quarter-car bench.

>>> import quartercar
>>> qc = quartercar.Client.from_env()            # QUARTERCAR_URL, QUARTERCAR_TOKEN
>>> run = qc.simulate(params={"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000},
...                   excitation={"kind": "release", "displacement_m": 0.05},
...                   duration_s=5, sample_rate_hz=200)
>>> run["analysis"]["modal"]["body"]["f_natural_hz"]   # [Hz]

Everything is SI: m, s, kg, N/m, N·s/m, N, Hz. Errors of the server raise
:class:`ProblemError`, which carries the server's problem document.
"""

from ._client import DEFAULT_URL, Client, dumps, run_row, sweep_frame, sweep_rows
from ._errors import JobError, JobTimeout, ProblemError, QuartercarError
from ._routes import ROUTES

__version__ = "0.1.0"

__all__ = [
    "Client",
    "DEFAULT_URL",
    "JobError",
    "JobTimeout",
    "ProblemError",
    "QuartercarError",
    "ROUTES",
    "dumps",
    "run_row",
    "sweep_frame",
    "sweep_rows",
    "__version__",
]
