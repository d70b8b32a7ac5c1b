"""Simulations of the paper's Table 1 bench, samples by name, runs, deletion."""

from __future__ import annotations

import uuid

import pytest

import quartercar
from conftest import BENCH, RELEASE, frames_required


def test_release_matches_the_paper(release_run):
    assert release_run["status"] == "succeeded"
    assert release_run["kind"] == "simulation"
    body = release_run["analysis"]["modal"]["body"]
    # the paper's 1.76 Hz for the Table 1 bench
    assert body["f_undamped_hz"] == pytest.approx(1.7617, abs=0.001)
    assert 0.15 < body["damping_ratio"] < 0.3
    assert release_run["n_samples"] == 1001
    assert release_run["tags"] == {"suite": "python", "step": "release"}


def test_samples_by_name(qc, release_run):
    columns = qc.samples(release_run["id"], channels=["t", "z_s"])
    assert list(columns) == ["t", "z_s"]
    t, z_s = columns["t"], columns["z_s"]
    assert len(t) == len(z_s) == 1001
    assert t[0] == 0.0 and t[-1] == pytest.approx(5.0)
    assert z_s[0] == pytest.approx(0.05, abs=1e-6)  # released from 0.05 m above equilibrium
    assert abs(z_s[-1]) < 0.002  # decayed by the end
    np = quartercar._optional.numpy()
    if np is not None:
        assert isinstance(t, np.ndarray) and t.dtype == float
    else:
        assert not frames_required(), "numpy should be installed for this run"
        assert isinstance(t, list)


def test_samples_every_channel(qc, release_run):
    columns = qc.samples(release_run["id"], channels=None)
    assert {c["name"] for c in release_run["channels"]} == set(columns)
    assert {"t", "z_s", "z_u", "travel", "tire_force"} <= set(columns)


def test_samples_as_frame(qc, release_run):
    pd = quartercar._optional.pandas()
    if pd is None:
        assert not frames_required(), "pandas should be installed for this run"
        with pytest.raises(ImportError):
            qc.samples(release_run["id"], as_frame=True)
        return
    frame = qc.samples(release_run["id"], channels=["t", "z_s", "z_u"], as_frame=True)
    assert list(frame.columns) == ["t", "z_s", "z_u"]
    assert len(frame) == 1001


def test_simulate_follows_a_queued_job(qc):
    # server_wait=0: the server answers 202 at once and the client polls the run.
    run = qc.simulate(
        params=BENCH, excitation=RELEASE, duration_s=20, sample_rate_hz=1000, wait=60, server_wait=0
    )
    assert run["status"] == "succeeded"
    assert run["n_samples"] == 20001
    assert run["name"] == "release"  # the server's default: the excitation kind


def test_simulate_with_extra_fields(qc):
    run = qc.simulate(
        name="step", params=BENCH, excitation={"kind": "step", "amplitude_m": 0.01, "t0_s": 0.1},
        duration_s=2, sample_rate_hz=100, notes="from the test",
    )
    assert run["notes"] == "from the test"
    assert run["excitation"]["kind"] == "step"


def test_runs_filters_and_delete(qc):
    mark = uuid.uuid4().hex[:8]
    made = [
        qc.simulate(name=f"k{k}", params={**BENCH, "k_s": k}, excitation=RELEASE, duration_s=2,
                    sample_rate_hz=100, tags={"mark": mark})
        for k in (150.0, 300.0)
    ]
    listed = qc.runs(tags={"mark": mark})
    assert sorted(r["id"] for r in listed) == sorted(r["id"] for r in made)
    stiff = qc.runs(tags=f"mark:{mark}", param={"k_s": (250, None)})
    assert [r["id"] for r in stiff] == [made[1]["id"]]
    oldest = qc.runs(tags={"mark": mark}, order="oldest", limit=1)
    assert [r["id"] for r in oldest] == [made[0]["id"]]
    # pagination: a limit above one page of 1 is followed across pages
    assert len(qc.runs(tags={"mark": mark}, limit=None, kind="simulation")) == 2

    qc.delete_run(made[0]["id"])
    with pytest.raises(quartercar.ProblemError) as err:
        qc.run(made[0]["id"])
    assert err.value.status == 404 and err.value.code == "not_found"
    assert [r["id"] for r in qc.runs(tags={"mark": mark})] == [made[1]["id"]]


def test_runs_as_frame(qc, release_run):
    pd = quartercar._optional.pandas()
    if pd is None:
        assert not frames_required(), "pandas should be installed for this run"
        with pytest.raises(ImportError):
            qc.runs(as_frame=True)
        return
    frame = qc.runs(tags={"step": "release"}, as_frame=True)
    row = frame[frame["id"] == release_run["id"]].iloc[0]
    assert row["k_s"] == 200.0 and row["tag.suite"] == "python"
    assert row["f_hz"] == pytest.approx(1.765, abs=0.01)


def test_modal_design_scale(qc):
    modal = qc.modal(BENCH, points=20)
    assert modal["modal"]["body"]["f_undamped_hz"] == pytest.approx(1.7617, abs=0.001)
    design = qc.design(m_s=1.6, m_u=0.6, k_t=10000, target_f_hz=1.5, target_zeta=0.3)
    assert design["modal"]["body"]["f_natural_hz"] == pytest.approx(1.5, abs=1e-6)
    assert design["modal"]["body"]["damping_ratio"] == pytest.approx(0.3, abs=1e-6)
    assert 100 < design["exact"]["k_s"] < 200
    scaled = qc.scale(BENCH, length_scale=10, metrics={"body_f_hz": 1.76})
    assert scaled["params"]["m_s"] == pytest.approx(1600.0)  # λ_M = λ_L³
    assert scaled["metrics"]["body_f_hz"] == pytest.approx(1.76 / 10**0.5)  # Froude time
