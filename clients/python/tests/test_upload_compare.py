"""Tracker uploads of the shared samples, their analysis, comparison and plots."""

from __future__ import annotations

import struct
import xml.etree.ElementTree as ET

import pytest

import quartercar
from conftest import BENCH, FIXTURES


def test_upload_tab_export(experiment):
    assert experiment["kind"] == "experiment" and experiment["status"] == "succeeded"
    assert experiment["name"] == "tab sample"
    free = experiment["analysis"]["z_s"]["free"]
    assert 1.5 < free["natural_frequency_hz"] < 2.5
    assert 0.05 < free["damping_ratio"] < 0.5
    meta = experiment["experiment"]["metadata"]
    assert meta["test"] == "free" and meta["load_kg"] == 1.0
    assert experiment["experiment"]["original"]["filename"] == "sample_tracker_tab.txt"
    assert experiment["params"]["k_s"] == 200.0  # sent flat as m_s=..&k_s=..
    assert experiment["tags"] == {"suite": "python", "step": "upload"}
    assert experiment["diagnostics"]["delimiter"] == "tab"


def test_upload_comma_decimal_csv(qc):
    run = qc.upload_tracker(
        FIXTURES / "sample_tracker_comma_decimal.csv", test="free", sprung="massa A",
        tags={"suite": "python"}, copy=True,
    )
    assert run["name"] == "sample_tracker_comma_decimal"  # the file name without extension
    assert run["diagnostics"]["decimal_separator"] == ","
    assert run["experiment"]["metadata"]["tracks"]["sprung"] == "massa A"
    assert 1.5 < run["analysis"]["z_s"]["free"]["natural_frequency_hz"] < 2.5
    assert qc.original(run["id"]) == (FIXTURES / "sample_tracker_comma_decimal.csv").read_bytes()


def test_upload_twice_is_a_duplicate_unless_copied(qc, experiment):
    # the same bytes with the same metadata (name and tags aside) are the same run
    again = qc.upload_tracker(FIXTURES / "sample_tracker_tab.txt", name="tab sample", test="free",
                              load_kg=1, params=BENCH)
    assert again["duplicate"] is True and again["id"] == experiment["id"]
    copy = qc.upload_tracker(FIXTURES / "sample_tracker_tab.txt", name="tab copy", copy=True)
    assert copy["duplicate"] is False and copy["id"] != experiment["id"]
    qc.delete_run(copy["id"])


def test_preview_stores_nothing(qc):
    before = len(qc.runs(limit=None))
    preview = qc.preview_tracker(FIXTURES / "export_space.txt")
    assert "z_s" in preview["channels"]
    assert len(qc.runs(limit=None)) == before


def test_unreadable_tracker_file_names_its_line(qc, tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("t\ty\n0.0\t0.5\n0.1\tabc\n0.2\t0.4\n")
    with pytest.raises(quartercar.ProblemError) as err:
        qc.upload_tracker(bad)
    assert err.value.status == 422
    assert err.value.code == "invalid_number"
    assert err.value.line == 3 and err.value.column == 2


def test_unknown_metadata_has_a_pointer(qc):
    with pytest.raises(quartercar.ProblemError) as err:
        qc.upload_tracker(FIXTURES / "sample_tracker_tab.txt", colour="red")
    assert err.value.code == "invalid_parameters"
    assert err.value.pointer == "/colour"


def test_samples_of_an_experiment(qc, experiment):
    columns = qc.samples(experiment["id"], channels=["t", "z_s"])
    assert len(columns["t"]) == experiment["n_samples"] == 181
    with pytest.raises(quartercar.ProblemError) as err:
        qc.samples(experiment["id"], channels=["t", "z_u"])  # no wheel track in this file
    assert err.value.code == "invalid_parameters" and err.value.parameter == "channels"


def test_compare_track_and_model(qc, experiment, release_run):
    result = qc.compare([experiment["id"], release_run["id"]], channel="z_s")
    assert result["reference"] == experiment["id"]
    assert [r["id"] for r in result["runs"]] == [experiment["id"], release_run["id"]]
    model = result["runs"][1]
    assert model["differences"]["frequency_hz"]["reference"] == pytest.approx(
        experiment["analysis"]["z_s"]["free"]["natural_frequency_hz"]
    )
    assert len(model["series"]["t"]) > 10
    other = qc.compare([experiment["id"], release_run["id"]], reference=release_run["id"], points=50)
    assert other["reference"] == release_run["id"]


def test_compare_needs_two_runs(qc, experiment):
    with pytest.raises(quartercar.ProblemError) as err:
        qc.compare([experiment["id"]])
    assert err.value.status == 422


def test_plot_svg(qc, experiment, release_run, tmp_path):
    path = qc.plot([experiment["id"], release_run["id"]], tmp_path / "cmp.svg", format="svg")
    root = ET.parse(path).getroot()  # well-formed XML
    assert root.tag.endswith("svg")
    assert root.get("width") == "900"
    wide = qc.plot([experiment["id"], release_run["id"]], tmp_path / "wide.svg", width=1200,
                   domain="frequency")
    assert ET.parse(wide).getroot().get("width") == "1200"


def test_plot_png(qc, experiment, release_run, tmp_path):
    path = qc.plot([experiment["id"], release_run["id"]], tmp_path / "cmp.png", format="png",
                   width=640, height=400, residuals=False)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])  # the IHDR chunk
    assert (width, height) == (640, 400)


def test_run_plot(qc, release_run, tmp_path):
    path = qc.run_plot(release_run["id"], tmp_path / "run.png", format="png", channel="travel")
    assert path.read_bytes()[:4] == b"\x89PNG"
    svg = qc.run_plot(release_run["id"], tmp_path / "run.svg", width=300, height=200)
    assert ET.parse(svg).getroot().get("height") == "200"
    with pytest.raises(ValueError):
        qc.run_plot(release_run["id"], tmp_path / "run.pdf", format="pdf")


def test_aggregate_by_ids_and_tags(qc, release_run):
    repeat = qc.simulate(name="repeat", params={**BENCH, "k_s": 210.0},
                         excitation={"kind": "release", "displacement_m": 0.05},
                         duration_s=5, sample_rate_hz=200, tags={"agg": "yes"})
    first = qc.simulate(name="repeat", params=BENCH, excitation={"kind": "release", "displacement_m": 0.05},
                        duration_s=5, sample_rate_hz=200, tags={"agg": "yes"})
    by_tag = qc.aggregate(tag={"agg": "yes"})
    assert sorted(by_tag["runs"]) == sorted([repeat["id"], first["id"]])
    freq = next(q for q in by_tag["quantities"] if q["name"] == "frequency_hz")
    assert freq["estimate"]["n"] == 2
    assert 1.76 < freq["estimate"]["mean"] < 1.81
    by_ids = qc.aggregate(runs=[repeat["id"], first["id"]])
    assert sorted(by_ids["runs"]) == sorted(by_tag["runs"])
    with pytest.raises(ValueError):
        qc.aggregate(runs=[first["id"]], tag="agg:yes")
