"""Fits and sweeps, followed to their end."""

from __future__ import annotations

import pytest

import quartercar
from conftest import BENCH, frames_required


def test_fit_follows_its_job(qc, experiment):
    study = qc.fit(experiment["id"], model=BENCH, free=["k_s", "c_s"], compare_models=False,
                   wait=120, progress=False)
    assert study["kind"] == "fit" and study["status"] == "succeeded"
    assert study["progress"] == 1.0
    fit = study["result"]["fit"]
    assert fit["converged"] is True
    assert fit["names"] == ["k_s", "c_s"]
    k_s = fit["estimates"]["k_s"]
    assert 150 < k_s["value"] < 300 and k_s["std_error"] > 0
    assert fit["rms_after_m"] <= fit["rms_before_m"]
    fitted = qc.run(study["result"]["fitted_run"])
    assert fitted["params"]["k_s"] == pytest.approx(k_s["value"])
    assert study["id"] in [s["id"] for s in qc.fits(status="succeeded")]


def test_fit_times_out_and_can_be_cancelled(qc, experiment, capsys):
    # wait=0: the client gives up at its first look, however fast the machine finishes
    # the fit (the progress bar is shown first, when tqdm is installed)
    with pytest.raises(quartercar.JobTimeout) as err:
        qc.fit(experiment["id"], model=BENCH, free=["k_s", "c_s", "f_c_s"], wait=0)
    printed = capsys.readouterr().err
    if quartercar._optional.tqdm() is not None:
        assert "fit" in printed and "%" in printed
    else:
        assert not frames_required(), "tqdm should be installed for this run"
        assert printed == ""
    assert err.value.job["status"] in ("queued", "running")
    assert qc.get_fit(err.value.job["id"])["kind"] == "fit"
    job = qc.cancel_job(err.value.job["id"])
    assert job["cancel_requested"] is True or job["status"] == "cancelled"


def test_fit_of_a_bad_parameter_has_a_pointer(qc, experiment):
    with pytest.raises(quartercar.ProblemError) as err:
        qc.fit(experiment["id"], model=BENCH, free=["spring"], progress=False)
    assert err.value.status == 422
    assert err.value.pointer is not None and err.value.pointer.startswith("/free")


def test_sweep_table(qc):
    base = {
        "params": BENCH,
        "excitation": {"kind": "road", "class": "C", "speed_m_s": 2.0, "seed": 7, "length_scale": 0.1},
        "duration_s": 5,
        "sample_rate_hz": 200,
    }
    study = qc.sweep(base=base, vary={"k_s": [150, 300], "c_s": [4, 16]},
                     metrics=["body_f_hz", "a_s_rms_m_s2", "tire_load_rms_ratio"], progress=False)
    result = study["result"]
    assert result["points"] == 4
    assert result["columns"] == ["k_s", "c_s", "body_f_hz", "a_s_rms_m_s2", "tire_load_rms_ratio"]
    assert qc.get_sweep(study["id"])["result"]["table"] == result["table"]
    assert study["id"] in [s["id"] for s in qc.sweeps()]
    rows = quartercar.sweep_rows(study)
    assert [(r["k_s"], r["c_s"]) for r in rows] == [(150, 4), (150, 16), (300, 4), (300, 16)]
    # a stiffer spring raises the body frequency
    assert rows[2]["body_f_hz"] > rows[0]["body_f_hz"]
    pd = quartercar._optional.pandas()
    if pd is None:
        assert not frames_required(), "pandas should be installed for this run"
        return
    frame = quartercar.sweep_frame(study)
    assert list(frame.columns) == result["columns"] and len(frame) == 4


def test_sweep_over_the_cap_is_refused(qc):
    base = {"params": BENCH, "excitation": {"kind": "release", "displacement_m": 0.05},
            "duration_s": 1, "sample_rate_hz": 100}
    with pytest.raises(quartercar.ProblemError) as err:
        # 400 x 300 = 120 000 points, above the server's 100 000
        qc.sweep(base=base, vary={"k_s": list(range(100, 500)), "c_s": list(range(1, 301))},
                 progress=False)
    assert err.value.status == 422 and err.value.pointer == "/vary"

