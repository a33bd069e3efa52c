"""A mission job flies its controllers in forked workers (one per core): the same tables and report as one by one."""

from __future__ import annotations

import pytest

from mission.engine.job import mission_job
from mission.scenario import load_scenario

FILES = ("summary.csv", "recalibrations.csv", "vibrations.csv", "passes.csv", "timeline.parquet", "report.html", "timeline.png", "ground_track.png")


@pytest.mark.parametrize("workers", [2, 3])
def test_workers_change_no_output(tmp_path, smoke_path, workers):
    sc = load_scenario(smoke_path)
    names = ["oracle", "ha", "model"]
    one = mission_job(sc, names, sc.seed, 2.0, tmp_path / "one", workers=1)
    many = mission_job(sc, names, sc.seed, 2.0, tmp_path / "many", workers=workers)
    assert [r.controller for r in many.results] == names and list(many.wall_s) == names
    for name in FILES:
        a, b = (tmp_path / "one" / name).read_bytes(), (tmp_path / "many" / name).read_bytes()
        if name == "report.html":
            a, b = a.replace(b"/one/", b"/X/"), b.replace(b"/many/", b"/X/")
        assert a == b, name
    assert set(many.made) == {"ground_track", "czml", "passes"}
    assert repr([r.summary for r in one.results]) == repr([r.summary for r in many.results])  # (NaN != NaN)
