"""Report consistency (issue 23): one unit per column, UTC and mission time agree, captions read the run's own
settings, ``mission runs`` quotes what the reports say, and lists comparisons and ``--set`` changes."""

from __future__ import annotations

import json
import re
import shutil
from datetime import datetime, timezone

import pandas as pd
import pytest

from mission.reporting import fmt
from mission.reporting.compare import compare_runs
from mission.reporting.mission_page import recalibration_caption
from mission.reporting.runfolder import set_overrides
from mission.reporting.runs import index_runs

START = datetime(2017, 5, 22, tzinfo=timezone.utc)


@pytest.mark.parametrize("t_s", [0.4, 0.6, 59.5, 3599.6, 86399.5, 10_000.49])
def test_utc_and_mission_time_of_one_instant_agree_to_the_second(t_s):
    # Both round to the nearest second (one used to truncate): their seconds fields are the same.
    assert fmt.utc(START, t_s)[-2:] == fmt.mission_time(t_s)[-2:]
    assert fmt.utc(START, 3599.6) == "2017-05-22 01:00:00" and fmt.mission_time(3599.6) == "T+01:00:00"


def test_a_duration_column_has_one_unit():
    # 106 s and 371 s (6.18 min) in one column: both in seconds, as the shortest reads best.
    cells = fmt.format_table(pd.DataFrame({"duration_s": [106.0, 371.0, 45.0]}), labels=False).duration_s.tolist()
    assert cells == ["106\u00a0s", "371\u00a0s", "45.0\u00a0s"]
    # A column of hours stays in hours; a missing value and an unreached time keep their words.
    assert fmt.durations([7300.0, 9000.0, float("nan"), float("inf")]) == ["2.03\u00a0h", "2.50\u00a0h", "—", "not reached"]


def test_an_energy_column_has_one_unit():
    assert fmt.energies([0.05, 0.2]) == ["0.0500\u00a0Wh", "0.200\u00a0Wh"]  # not 50.0 mWh beside 0.200 Wh
    assert fmt.energies([0.05, 0.02]) == ["50.0\u00a0mWh", "20.0\u00a0mWh"]
    cells = fmt.format_table(pd.DataFrame({"alignment_energy_Wh": [33.96, 0.0291]}), labels=False)
    assert [c.split("\u00a0")[1] for c in cells.alignment_energy_Wh] == ["Wh", "Wh"]


def test_the_mission_pages_tables_keep_one_unit_per_column(report_folders):
    from .test_reports import _read

    page = _read(report_folders["run"] / "report.html")
    header, *rows = page.tables["passes"]
    units = {re.sub(r"^[\d.,\s\u2009−-]+", "", r[header.index("duration")]) for r in rows}
    assert len(units) == 1, units
    header, *rows = page.tables["summary"]
    for name in ("median time to align", "alignment energy"):
        row = next(r for r in rows if r[0] == name)
        shown = {re.sub(r"^[\d.,\s\u2009−-]+", "", v) for v in row[1:] if v not in ("—", "not reached")}
        assert len(shown) <= 1, (name, row)


def test_terminal_tables_format_seconds_and_fractions():
    frame = pd.DataFrame(
        {"controller": ["ha", "oracle"], "median_time_to_align_s": [1168.866, 4.2], "uptime": [0.9172, 0.99], "alignment_auc": [0.8868, float("nan")]}
    )
    text = fmt.text_table(frame)
    assert "1168.866" not in text and "1169 s" in text and "4.20 s" in text
    assert "91.7 %" in text and "0.887" in text and " - " in text + " "  # a blank prints as '-'
    assert "\u00a0" not in text and "−" not in text  # pastes and greps as plain text


def test_the_recalibration_caption_reads_the_runs_alignment_target(report_folders):
    assert "reached 80 % of the predicted maximum" in recalibration_caption(0.8)
    from mission.scenario import load_scenario

    from .conftest import SMOKE

    target = load_scenario(SMOKE).schedule.alignment_target
    text = (report_folders["run"] / "report.html").read_text(encoding="utf-8")
    assert target == 0.95 and "reached 95 % of the predicted maximum" in text  # smoke keeps the default target
    assert "reached 90 % of the maximum" not in text


def test_runs_quotes_the_source_reports_own_temperatures(report_folders):
    folder = report_folders["source"]
    numbers = json.loads((folder / "headline.json").read_text())
    row = index_runs(folder).iloc[0]
    for key in ("degeneracy_temperature_C", "peak_brightness_temperature_C"):
        shown = fmt.quantity(numbers[key], "°C", 4)
        assert shown in row.headline
        assert shown in (folder / "report.html").read_text(encoding="utf-8")  # the report's headline table
    assert "table's grid" not in row.headline


def test_runs_lists_set_changes_and_comparisons(report_folders, tmp_path):
    assert set_overrides("mission run x.yaml --set a.b=1 --orbits 2 --set=c='x y'") == ["a.b=1", "c=x y"]
    root = tmp_path / "reports"
    run = root / "run"
    shutil.copytree(report_folders["run"], run)
    prov = json.loads((run / "provenance.json").read_text())
    prov["command"] = "mission run scenarios/smoke.yaml --set thermal.oven.setpoint_C=30 --set power.capacity_Wh=80"
    (run / "provenance.json").write_text(json.dumps(prov))
    compare_runs(run, report_folders["run"], root / "compare" / "a_vs_b")
    index = index_runs(root).set_index("kind")
    assert index.loc["run", "overrides"] == "thermal.oven.setpoint_C=30 power.capacity_Wh=80"
    cmp = index.loc["compare"]
    assert cmp.report == "compare/a_vs_b/report.html" and str(run) in cmp.headline and cmp.scenario == "smoke"


def test_a_finished_folder_holds_no_lock_file(report_folders, tmp_path):
    from mission.errors import MissionError
    from mission.reporting.outdir import LOCK, claim

    for folder in report_folders.values():
        assert not (folder / LOCK).exists(), folder
    users = tmp_path / "mine"
    users.mkdir()
    (users / "notes.txt").write_text("mine")
    with pytest.raises(MissionError, match="did not write"):
        claim(users, "run", force=True)
    assert sorted(p.name for p in users.iterdir()) == ["notes.txt"]  # a refused claim leaves nothing behind
