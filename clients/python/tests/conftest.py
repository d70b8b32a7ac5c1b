"""Fixtures: one real quartercar server in class mode on a fresh database.

The binary is ``$QUARTERCAR_BIN``, or ``target/debug/quartercar`` under the repository
root (what ``cargo test`` builds). A missing binary is an error, never a skip.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional, Tuple

import pytest
import requests

import quartercar

REPO = Path(__file__).resolve().parents[3]
FIXTURES = REPO / "tests" / "fixtures" / "tracker"

#: The paper's Table 1 bench [kg, kg, N/m, N·s/m, N/m].
BENCH = {"m_s": 1.6, "m_u": 0.6, "k_s": 200.0, "c_s": 8.0, "k_t": 10000.0}
RELEASE = {"kind": "release", "displacement_m": 0.05}

COURSE = "QC-TEST"
TEAM = "Team A"
OTHER_TEAM = "Team B"


def binary() -> Path:
    configured = os.environ.get("QUARTERCAR_BIN")
    path = Path(configured) if configured else REPO / "target" / "debug" / "quartercar"
    if not path.is_absolute():
        path = (REPO / path) if not configured else Path.cwd() / path
    if not path.exists():
        raise RuntimeError(
            f"no quartercar binary at {path}: build it (cargo build) or set QUARTERCAR_BIN"
        )
    return path


@dataclass
class Server:
    url: str
    bin: Path
    database: Path
    instructor: str
    token: str
    course_code: str
    process: subprocess.Popen
    log: List[str] = field(default_factory=list)


def _admin(bin: Path, database: Path, *args: str) -> str:
    done = subprocess.run(
        [str(bin), "admin", "--database", str(database), *args],
        capture_output=True,
        text=True,
        timeout=60,
    )
    if done.returncode != 0:
        raise RuntimeError(f"admin {' '.join(args)} failed: {done.stdout}{done.stderr}")
    return done.stdout + done.stderr


def _pump(stream: Any, sink: List[str], found: "threading.Event", url: List[str]) -> None:
    for line in stream:
        sink.append(line)
        match = re.search(r"listening on (http://\S+)", line)
        if match and not url:
            url.append(match.group(1))
            found.set()


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    bin = binary()
    folder = tmp_path_factory.mktemp("server")
    database = folder / "quartercar.db"
    out = _admin(
        bin, database, "init", "--course", COURSE, "--title", "Python client tests", "--instructor", "ines"
    )
    tokens = re.findall(r"\bqc_[0-9A-Za-z]+", out)
    assert tokens, f"admin init printed no token: {out}"
    _admin(
        bin, database, "add-person", "--course", COURSE, "--username", "stu1",
        "--name", "Student One", "--role", "student", "--team", TEAM,
    )
    _admin(
        bin, database, "add-person", "--course", COURSE, "--username", "stu2",
        "--name", "Student Two", "--role", "student", "--team", OTHER_TEAM,
    )
    process = subprocess.Popen(
        [str(bin), "serve", "--database", str(database), "--bind", "127.0.0.1:0", "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    log: List[str] = []
    found = threading.Event()
    url: List[str] = []
    threading.Thread(target=_pump, args=(process.stdout, log, found, url), daemon=True).start()
    try:
        if not found.wait(30):
            raise RuntimeError("server did not report its address:\n" + "".join(log))
        deadline = time.monotonic() + 30
        while True:
            try:
                if requests.get(url[0] + "/healthz", timeout=2).status_code == 200:
                    break
            except requests.ConnectionError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError("server not healthy:\n" + "".join(log))
            time.sleep(0.1)
        yield Server(url[0], bin, database, "ines", tokens[0], COURSE, process, log)
    finally:
        process.terminate()
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(10)


class Recorder:
    """Every request the test clients sent: (method, path, query keys, JSON body keys)."""

    def __init__(self) -> None:
        self.calls: List[Tuple[str, str, Tuple[str, ...], Optional[Tuple[str, ...]]]] = []

    def hook(self, response: requests.Response, *args: Any, **kwargs: Any) -> None:
        request = response.request
        parsed = requests.utils.urlparse(request.url)
        query = tuple(sorted({part.split("=", 1)[0] for part in parsed.query.split("&") if part}))
        body_keys: Optional[Tuple[str, ...]] = None
        ctype = request.headers.get("Content-Type", "")
        if request.body and ctype.startswith("application/json"):
            import json

            body = json.loads(request.body)
            if isinstance(body, dict):
                body_keys = tuple(sorted(body))
        self.calls.append((request.method or "", parsed.path, query, body_keys))


@pytest.fixture(scope="session")
def recorder() -> Recorder:
    return Recorder()


@pytest.fixture(scope="session")
def make_client(server: Server, recorder: Recorder) -> Any:
    def make(token: Optional[str] = "instructor", **kwargs: Any) -> quartercar.Client:
        session = requests.Session()
        session.hooks["response"].append(recorder.hook)
        secret = server.token if token == "instructor" else token
        return quartercar.Client(server.url, token=secret, session=session, **kwargs)

    return make


@pytest.fixture(scope="session")
def qc(make_client: Any) -> quartercar.Client:
    return make_client()


@pytest.fixture(scope="session")
def release_run(qc: quartercar.Client) -> Dict[str, Any]:
    return qc.simulate(
        name="release table 1", params=BENCH, excitation=RELEASE, duration_s=5, sample_rate_hz=200,
        tags={"suite": "python", "step": "release"},
    )


@pytest.fixture(scope="session")
def experiment(qc: quartercar.Client) -> Dict[str, Any]:
    return qc.upload_tracker(
        FIXTURES / "sample_tracker_tab.txt", name="tab sample", test="free",
        tags={"suite": "python", "step": "upload"}, load_kg=1, params=BENCH,
    )


def frames_required() -> bool:
    """ci.sh installs pandas and numpy and sets this, so their paths cannot go untested."""
    return os.environ.get("QUARTERCAR_TEST_FRAMES") == "1"


def pytest_report_header(config: Any) -> str:
    try:
        where = str(binary())
    except RuntimeError as err:
        where = str(err)
    return f"quartercar binary: {where}; python {sys.version.split()[0]}"
