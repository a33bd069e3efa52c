"""``compare`` and ``runs`` back ends: two run folders side by side, an index of run folders."""

import shutil

import pandas as pd
import pytest
import yaml

from mission.errors import MissionError
from mission.reporting.compare import compare_runs
from mission.reporting.runs import INDEX_COLUMNS, index_runs, write_index_html, write_runs_index


@pytest.fixture
def two_runs(report_folders, tmp_path):
    """Run A and a copy B with one scenario field and one headline figure changed."""
    a = report_folders["run"]
    b = tmp_path / "b"
    shutil.copytree(a, b)
    scen = yaml.safe_load((b / "scenario.resolved.yaml").read_text())
    scen["thermal"]["oven"]["setpoint_C"] = 30.0
    (b / "scenario.resolved.yaml").write_text(yaml.safe_dump(scen, sort_keys=False))
    summary = pd.read_csv(b / "summary.csv")
    summary.loc[summary.controller == "ha", "uptime"] -= 0.05
    summary.to_csv(b / "summary.csv", index=False)
    return a, b


def test_compare_lists_what_differs_and_the_differences(two_runs, tmp_path):
    a, b = two_runs
    page = compare_runs(a, b, tmp_path / "cmp")
    assert page == tmp_path / "cmp" / "report.html" and page.is_file()
    table = pd.read_csv(tmp_path / "cmp" / "comparison.csv")
    ha = table[(table.controller == "ha") & (table.quantity == "uptime")].iloc[0]
    assert ha.B_minus_A == pytest.approx(-0.05, abs=1e-12)
    same = table[table.quantity == "heater_energy_Wh"]
    assert (same.B_minus_A == 0).all()
    text = page.read_text(encoding="utf-8")
    assert "thermal.oven.setpoint_C" in text and "−5.00\u00a0pp" in text
    has_recal = len(pd.read_csv(a / "recalibrations.csv")) > 0
    assert text.count("<img") == (2 if has_recal else 1)  # the ROC only when there were recalibrations


@pytest.mark.parametrize("kind", ["benchmark", "source", "sweep"])
def test_compare_refuses_a_folder_that_is_not_a_mission_run(report_folders, tmp_path, kind):
    with pytest.raises(MissionError, match=f"is a {kind} folder, not a mission run"):
        compare_runs(report_folders["run"], report_folders[kind], tmp_path / "cmp")


def test_compare_refuses_missing_and_empty_folders(report_folders, tmp_path):
    with pytest.raises(MissionError, match="no such folder"):
        compare_runs(report_folders["run"], tmp_path / "nowhere", tmp_path / "cmp")
    (tmp_path / "empty").mkdir()
    with pytest.raises(MissionError, match="not a mission run folder"):
        compare_runs(tmp_path / "empty", report_folders["run"], tmp_path / "cmp")


def test_index_has_one_row_per_folder_with_kind_and_headline(report_folders, tmp_path):
    root = report_folders["run"].parent
    (root / "not-a-run").mkdir(exist_ok=True)
    index = index_runs(root)
    assert list(index.columns) == INDEX_COLUMNS
    assert sorted(index.kind) == ["benchmark", "run", "source", "sweep"]
    assert (index.scenario == "smoke").all()
    row = index.set_index("kind").loc["run"]
    assert row.controllers == "ha,oracle" and row.seed == 7 and row.span == "2 orbits"
    assert "ha: uptime" in row.headline and "%" in row.headline
    assert index.stamp.is_monotonic_decreasing
    assert (index.report != "").all()
    for out in (write_runs_index(index, root / "runs.html"), write_index_html(root, index)):
        text = out.read_text(encoding="utf-8")
        for rel in index.report:
            assert f'href="{rel}"' in text and (root / rel).is_file()
    assert write_index_html(root) == root / "index.html"


def test_index_of_an_empty_or_missing_root_is_empty(tmp_path):
    assert index_runs(tmp_path).empty
    assert list(index_runs(tmp_path / "missing").columns) == INDEX_COLUMNS
