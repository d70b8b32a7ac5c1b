"""Drift check: the client's routes, query parameters and body fields against the served
OpenAPI document. Runs last (file name) so it also sees every request the other tests sent."""

from __future__ import annotations

import re
from typing import Any, Dict, Set

import pytest

import quartercar
from conftest import BENCH


@pytest.fixture(scope="module")
def openapi(qc) -> Dict[str, Any]:
    doc = qc.openapi()
    assert doc["openapi"].startswith("3.")
    return doc


def _resolve(doc: Dict[str, Any], schema: Dict[str, Any]) -> Dict[str, Any]:
    while "$ref" in schema:
        name = schema["$ref"].rsplit("/", 1)[-1]
        schema = doc["components"]["schemas"][name]
    return schema


def _properties(doc: Dict[str, Any], schema: Dict[str, Any]) -> Set[str]:
    schema = _resolve(doc, schema)
    names = set(schema.get("properties", {}))
    for part in schema.get("allOf", []):
        names |= _properties(doc, part)
    return names


def _template_regex(template: str) -> "re.Pattern[str]":
    return re.compile("^" + re.sub(r"\\\{[^}]+\\\}", "[^/]+", re.escape(template)) + "$")


def test_every_route_of_the_client_is_served(openapi):
    paths = openapi["paths"]
    missing = [
        f"{method} {template} ({name})"
        for name, (method, template) in quartercar.ROUTES.items()
        if method.lower() not in paths.get(template, {})
    ]
    assert not missing, f"routes the client calls but the server does not document: {missing}"


def test_the_route_table_is_not_vacuous(openapi):
    assert len(quartercar.ROUTES) >= 35
    assert ("POST", "/api/v1/simulations") in quartercar.ROUTES.values()


def test_calls_not_otherwise_covered(qc, release_run, experiment):
    # Routes of the table that no other test needs, so that every one is exercised.
    assert qc.health()["status"] == "ok"
    spectrum = qc.spectrum(release_run["id"], points=64)
    assert spectrum["channel"] == "z_s" and spectrum["peak"]["frequency_hz"] == pytest.approx(1.72, abs=0.1)
    job_id = release_run["job"]["id"]
    assert qc.job(job_id)["status"] == "succeeded"
    with pytest.raises(quartercar.ProblemError) as err:
        qc.cancel_job(job_id)
    assert err.value.status == 409
    qc.logout()  # no page session: a no-op that answers 204


def test_every_request_sent_matches_the_document(openapi, recorder):
    doc = openapi
    table = [(m, t, _template_regex(t)) for m, t in
             list(quartercar.ROUTES.values()) + list(quartercar._routes.META_ROUTES.values())]
    metadata = _properties(doc, {"$ref": "#/components/schemas/ExperimentMetadata"})
    flat_upload = metadata | {"tag", "sprung", "unsprung", "m_s", "m_u", "k_s", "c_s", "k_t", "c_t",
                              "f_c_s", "f_c_u"}
    used: Set[str] = set()
    problems = []
    assert len(recorder.calls) > 50, "the other tests should have sent their requests first"
    for method, path, query, body_keys in recorder.calls:
        matches = [(m, t) for m, t, rx in table if m == method and rx.match(path)]
        if not matches:
            problems.append(f"{method} {path}: not in the client's route table")
            continue
        _, template = max(matches, key=lambda mt: len(mt[1]))
        used.add(f"{method} {template}")
        operation = doc["paths"].get(template, {}).get(method.lower())
        if operation is None:
            continue  # the meta route
        documented = {p["name"] for p in operation.get("parameters", []) if p["in"] == "query"}
        if template.startswith("/api/v1/experiments"):
            documented |= flat_upload
        extra = set(query) - documented - {"colour"}  # sent on purpose by the error tests
        if extra:
            problems.append(f"{method} {template}: undocumented query parameters {sorted(extra)}")
        if body_keys is not None:
            schema = operation["requestBody"]["content"]["application/json"]["schema"]
            allowed = _properties(doc, schema)
            unknown = set(body_keys) - allowed
            # `colour` is sent on purpose by the error tests
            if unknown - {"colour"}:
                problems.append(f"{method} {template}: undocumented body fields {sorted(unknown)}")
    assert not problems, problems
    never = sorted(f"{m} {t}" for m, t in quartercar.ROUTES.values() if f"{m} {t}" not in used)
    assert not never, f"routes of the table no test exercised: {never}"
