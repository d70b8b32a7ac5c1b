"""Problem documents, credentials, tokens, and retries on 429/503."""

from __future__ import annotations

import http.server
import threading
import time
import uuid
from typing import Iterator, List, Tuple

import pytest
import requests

import quartercar
from conftest import BENCH, FIXTURES, RELEASE
from losing_relay import LosingRelay


def test_bad_request_raises_problem_with_pointer(qc):
    with pytest.raises(quartercar.ProblemError) as err:
        qc.simulate(params={**BENCH, "m_s": -1.6}, excitation=RELEASE, duration_s=1, sample_rate_hz=100)
    problem = err.value
    assert problem.status == 422
    assert problem.code == "invalid_parameters"
    assert problem.pointer == "/params/m_s"
    assert problem.problem["errors"][0]["pointer"] == "/params/m_s"
    assert "/params/m_s" in str(problem)
    assert isinstance(problem, Exception)


def test_unknown_field_via_extra(qc):
    with pytest.raises(quartercar.ProblemError) as err:
        qc.simulate(params=BENCH, excitation=RELEASE, duration_s=1, sample_rate_hz=100, colour="red")
    assert err.value.code == "invalid_parameters" and err.value.pointer == "/colour"


def test_unknown_run_is_not_found(qc):
    with pytest.raises(quartercar.ProblemError) as err:
        qc.run("0" * 32)
    assert err.value.status == 404 and err.value.code == "not_found"


@pytest.mark.parametrize("token", [None, "qc_" + "x" * 49, "not-a-token"])
def test_missing_or_unknown_token_is_unauthenticated(make_client, token):
    anonymous = make_client(token=token)
    with pytest.raises(quartercar.ProblemError) as err:
        anonymous.runs()
    assert err.value.status == 401
    assert err.value.code == "unauthenticated"


def test_session_tells_who_i_am(qc, server):
    me = qc.session()
    assert me["mode"] == "class"
    assert me["username"] == server.instructor
    assert me["credential"] == "token"
    assert [c["code"] for c in me["courses"]] == [server.course_code]
    assert me["courses"][0]["role"] == "instructor"


def test_token_lifecycle(qc, make_client):
    created = qc.create_token("python read-only", ["runs:read"])
    secret = created["token"]
    assert secret.startswith("qc_") and created["scopes"] == "runs:read"
    assert created["id"] in [t["id"] for t in qc.tokens()]
    assert all(t.get("token") is None for t in qc.tokens())  # secrets shown once only

    reader = make_client(token=secret)
    assert isinstance(reader.runs(limit=1), list)
    with pytest.raises(quartercar.ProblemError) as err:
        reader.simulate(params=BENCH, excitation=RELEASE, duration_s=1, sample_rate_hz=100)
    assert err.value.status == 403 and err.value.code == "forbidden"

    revoked = qc.revoke_token(created["id"])
    assert revoked["revoked_at"] is not None
    with pytest.raises(quartercar.ProblemError) as err:
        reader.runs(limit=1)
    assert err.value.status == 401 and err.value.code == "unauthenticated"


def test_login_rate_limit_answers_429_with_retry_after(make_client):
    # Sign-in attempts are limited per username: a made-up one keeps other tests clear.
    anonymous = make_client(token=None, retries=0)
    name = "nobody-" + uuid.uuid4().hex[:6]
    seen: List[int] = []
    for _ in range(20):
        try:
            anonymous.login(name, "wrong password")
        except quartercar.ProblemError as err:
            seen.append(err.status)
            if err.status == 429:
                assert err.code == "too_many_attempts"
                assert err.retry_after is not None and err.retry_after > 0
                break
    assert seen[0] == 401 and seen[-1] == 429, seen
    # With retries but a Retry-After above max_retry_wait, the client gives up at once.
    impatient = make_client(token=None, retries=3, max_retry_wait=0.5)
    started = time.monotonic()
    with pytest.raises(quartercar.ProblemError) as err:
        impatient.login(name, "wrong password")
    assert err.value.status == 429 and time.monotonic() - started < 5


# --------------------------------------------------------------------- a scripted server


class Script(http.server.BaseHTTPRequestHandler):
    """Answers from a list of (status, headers, body); records what it was sent."""

    answers: List[Tuple[int, dict, bytes]] = []
    seen: List[Tuple[str, str, float]] = []
    delay_s = 0.0

    def do_GET(self) -> None:
        type(self).seen.append((self.path, self.headers.get("Authorization") or "", time.monotonic()))
        time.sleep(type(self).delay_s)
        status, headers, body = type(self).answers.pop(0) if type(self).answers else (200, {}, b"{}")
        self.send_response(status)
        for key, value in headers.items():
            self.send_header(key, value)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args) -> None:  # quiet
        pass


@pytest.fixture
def scripted() -> Iterator[str]:
    Script.answers, Script.seen, Script.delay_s = [], [], 0.0
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Script)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{httpd.server_address[1]}"
    finally:
        httpd.shutdown()
        httpd.server_close()


HEALTHY = (200, {"Content-Type": "application/json"}, b'{"status": "ok"}')
BUSY = b'{"code": "queue_full", "status": 429, "title": "Busy"}'


def test_retry_honours_retry_after(scripted):
    Script.answers = [(429, {"Retry-After": "1", "Content-Type": "application/problem+json"}, BUSY), HEALTHY]
    client = quartercar.Client(scripted, token="qc_secret", retries=3)
    started = time.monotonic()
    assert client.health() == {"status": "ok"}
    assert len(Script.seen) == 2
    assert Script.seen[1][2] - Script.seen[0][2] >= 0.95  # waited the second asked for
    assert time.monotonic() - started < 5
    assert all(auth == "Bearer qc_secret" for _, auth, _ in Script.seen)


def test_retry_on_503_and_gives_up_after_retries(scripted):
    unavailable = (503, {"Retry-After": "0"}, b"down for maintenance")
    Script.answers = [unavailable] * 5
    client = quartercar.Client(scripted, retries=2)
    with pytest.raises(quartercar.ProblemError) as err:
        client.health()
    assert err.value.status == 503
    assert err.value.code is None and "maintenance" in (err.value.detail or "")
    assert len(Script.seen) == 3  # the first try and two retries
    assert all(auth == "" for _, auth, _ in Script.seen)  # no token, no header


def test_no_retry_when_retries_is_zero(scripted):
    Script.answers = [(429, {"Retry-After": "0", "Content-Type": "application/problem+json"}, BUSY), HEALTHY]
    client = quartercar.Client(scripted, retries=0)
    with pytest.raises(quartercar.ProblemError) as err:
        client.health()
    assert err.value.code == "queue_full" and err.value.retry_after == 0
    assert len(Script.seen) == 1


def test_every_request_has_a_timeout(scripted):
    Script.delay_s = 2.0
    client = quartercar.Client(scripted, timeout=0.3, retries=0)
    started = time.monotonic()
    with pytest.raises(requests.Timeout):
        client.health()
    assert time.monotonic() - started < 1.5


def test_from_env(monkeypatch, scripted):
    monkeypatch.setenv("QUARTERCAR_URL", scripted + "/")
    monkeypatch.setenv("QUARTERCAR_TOKEN", "qc_fromenv")
    client = quartercar.Client.from_env()
    assert client.url == scripted and client.token == "qc_fromenv"
    client.health()
    assert Script.seen[-1][0] == "/healthz" and Script.seen[-1][1] == "Bearer qc_fromenv"
    monkeypatch.delenv("QUARTERCAR_URL")
    monkeypatch.delenv("QUARTERCAR_TOKEN")
    default = quartercar.Client.from_env()
    assert default.url == "http://127.0.0.1:8080" and default.token is None


# ------------------------------------------------- a submission whose answer is lost


def test_a_submission_whose_answer_was_lost_is_retried_and_queued_once(server, qc):
    relay = LosingRelay(server.url)
    try:
        client = quartercar.Client(relay.url, token=server.token, retries=2)
        name = f"lost answer {uuid.uuid4()}"
        run = client.simulate(
            name=name, params=BENCH, excitation=RELEASE, duration_s=1, sample_rate_hz=50
        )
    finally:
        relay.close()
    assert relay.connections >= 2  # the lost attempt and its retry
    assert run["status"] == "succeeded"
    stored = qc.runs(name=name)
    assert [r["id"] for r in stored] == [run["id"]]


def test_an_upload_whose_answer_was_lost_is_retried_and_stored_once(server, qc):
    relay = LosingRelay(server.url)
    try:
        client = quartercar.Client(relay.url, token=server.token, retries=2)
        name = f"lost upload {uuid.uuid4()}"
        # A copy: without the key, the retry would store a second run.
        run = client.upload_tracker(
            FIXTURES / "sample_tracker_tab.txt", name=name, test="free", copy=True
        )
    finally:
        relay.close()
    assert relay.connections >= 2
    assert run["duplicate"] is False
    stored = qc.runs(name=name)
    assert [r["id"] for r in stored] == [run["id"]]
