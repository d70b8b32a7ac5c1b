"""Every route the client calls, by name.

The client builds each request from this table and nothing else, so the table is the
whole of what it expects of the server. The test suite checks every entry against the
served OpenAPI document (``GET /api/v1/openapi.json``): a route renamed or removed on
the server side fails that test instead of failing a student's lab script.
"""

from __future__ import annotations

from typing import Dict, Tuple

#: name -> (HTTP method, path template as written in the OpenAPI document)
ROUTES: Dict[str, Tuple[str, str]] = {
    "health": ("GET", "/healthz"),
    # runs
    "simulate": ("POST", "/api/v1/simulations"),
    "upload": ("POST", "/api/v1/experiments"),
    "preview": ("POST", "/api/v1/experiments/preview"),
    "runs": ("GET", "/api/v1/runs"),
    "run": ("GET", "/api/v1/runs/{id}"),
    "delete_run": ("DELETE", "/api/v1/runs/{id}"),
    "samples": ("GET", "/api/v1/runs/{id}/samples"),
    "spectrum": ("GET", "/api/v1/runs/{id}/spectrum"),
    "original": ("GET", "/api/v1/runs/{id}/original"),
    "run_plot_svg": ("GET", "/api/v1/runs/{id}/plot.svg"),
    "run_plot_png": ("GET", "/api/v1/runs/{id}/plot.png"),
    # jobs
    "job": ("GET", "/api/v1/jobs/{id}"),
    "cancel_job": ("DELETE", "/api/v1/jobs/{id}"),
    # comparison
    "compare": ("POST", "/api/v1/compare"),
    "compare_plot_svg": ("GET", "/api/v1/compare/plot.svg"),
    "compare_plot_png": ("GET", "/api/v1/compare/plot.png"),
    "aggregate": ("GET", "/api/v1/aggregates"),
    # studies
    "fit": ("POST", "/api/v1/fits"),
    "fit_status": ("GET", "/api/v1/fits/{id}"),
    "fits": ("GET", "/api/v1/fits"),
    "sweep": ("POST", "/api/v1/sweeps"),
    "sweep_status": ("GET", "/api/v1/sweeps/{id}"),
    "sweeps": ("GET", "/api/v1/sweeps"),
    # calculators
    "design": ("POST", "/api/v1/design"),
    "scale": ("POST", "/api/v1/scale"),
    "modal": ("POST", "/api/v1/modal"),
    # accounts
    "session": ("GET", "/api/v1/session"),
    "login": ("POST", "/api/v1/session"),
    "logout": ("DELETE", "/api/v1/session"),
    "tokens": ("GET", "/api/v1/account/tokens"),
    "create_token": ("POST", "/api/v1/account/tokens"),
    "revoke_token": ("DELETE", "/api/v1/account/tokens/{id}"),
    # class (instructors)
    "course": ("GET", "/api/v1/courses/{id}"),
    "course_summary": ("GET", "/api/v1/courses/{id}/summary"),
    "course_export_csv": ("GET", "/api/v1/courses/{id}/export.csv"),
    "course_export_json": ("GET", "/api/v1/courses/{id}/export.json"),
    "course_roster": ("GET", "/api/v1/courses/{id}/roster"),
    "course_bench_token": ("POST", "/api/v1/courses/{id}/bench-tokens"),
}

#: Routes that serve the description of the API itself, so the document does not list
#: them among its own paths.
META_ROUTES: Dict[str, Tuple[str, str]] = {
    "openapi": ("GET", "/api/v1/openapi.json"),
}

#: The routes that queue a job or store an upload. The client sends each such request
#: with an ``Idempotency-Key`` of its own, the same on every retry, so that a retry of a
#: request whose answer was lost is answered with the job it queued or the run it stored
#: instead of a second.
SUBMISSIONS = frozenset({"simulate", "fit", "sweep", "upload"})
