"""The instructor's side: bench tokens, course summary and export."""

from __future__ import annotations

import csv
import io

import pytest

import quartercar
from conftest import BENCH, FIXTURES, OTHER_TEAM, TEAM, frames_required


@pytest.fixture(scope="module")
def team_runs(qc, make_client, server):
    bench = qc.create_bench_token(server.course_code, TEAM, "bench PC 1")
    assert bench["team"] == TEAM and bench["token"].startswith("qc_")
    lab_pc = make_client(token=bench["token"])
    assert lab_pc.session()["credential"] == "bench_token"
    runs = [
        lab_pc.upload_tracker(FIXTURES / name, name=f"team run {i}", test="free", load_kg=1,
                              params=BENCH, copy=True)
        for i, name in enumerate(
            ["sample_tracker_tab.txt", "sample_tracker_comma_decimal.csv", "sample_tracker_tab.txt"]
        )
    ]
    assert all(r["owner"]["team"] == TEAM for r in runs)
    return runs


def test_course_id_from_code(qc, server):
    cid = qc.course_id(server.course_code)
    assert len(cid) == 32 and cid != server.course_code
    assert qc.course(server.course_code)["code"] == server.course_code


def test_course_summary(qc, server, team_runs):
    summary = qc.course_summary(server.course_code)
    rows = [r for r in summary["rows"] if r["team"] == TEAM]
    assert len(rows) == 1
    row = rows[0]
    assert row["runs"] == 3 and row["test"] == "free" and row["load_kg"] == 1.0
    assert 1.5 < row["frequency_hz"]["mean"] < 2.5
    assert row["frequency_hz"]["n"] == 3
    assert row["flags"]["too_few_runs"] is False  # the server asks for 3
    text = qc.course_summary(server.course_code, format="csv")
    header = next(csv.reader(io.StringIO(text)))
    assert header[:2] == ["team", "test"] and "frequency_hz_mean" in header


def test_course_export(qc, server, team_runs):
    records = qc.course_export(server.course_code)
    by_id = {r["id"]: r for r in records}
    for run in team_runs:
        assert by_id[run["id"]]["team"] == TEAM
        assert by_id[run["id"]]["kind"] == "experiment"
    text = qc.course_export(server.course_code, format="csv")
    rows = list(csv.DictReader(io.StringIO(text)))
    assert {r["id"] for r in rows} == set(by_id)
    with pytest.raises(ValueError):
        qc.course_export(server.course_code, format="xlsx")


def test_course_frames(qc, server, team_runs):
    pd = quartercar._optional.pandas()
    if pd is None:
        assert not frames_required(), "pandas should be installed for this run"
        return
    frame = qc.course_export(server.course_code, as_frame=True)
    assert set(r["id"] for r in team_runs) <= set(frame["id"])
    summary = qc.course_summary(server.course_code, as_frame=True)
    assert "frequency_hz.mean" in summary.columns
    assert (summary["team"] == TEAM).sum() == 1


def test_another_team_sees_only_its_own_runs(make_client, server, team_runs, qc):
    # Before the course's release instant a team reads its own runs and the staff's only.
    bench = qc.create_bench_token(server.course_code, OTHER_TEAM, "bench PC 2")
    other = make_client(token=bench["token"])
    records = other.course_export(qc.course_id(server.course_code))
    assert not {r["id"] for r in team_runs} & {r["id"] for r in records}
    assert all(r["team"] != TEAM for r in records)
    with pytest.raises(quartercar.ProblemError) as err:
        other.run(team_runs[0]["id"])
    assert err.value.status == 404
    with pytest.raises(quartercar.ProblemError) as err:
        other.roster(qc.course_id(server.course_code))
    assert err.value.status == 403 and err.value.code == "forbidden"
    assert [m["role"] for m in qc.roster(server.course_code) if m.get("username") == "stu1"] == ["student"]
