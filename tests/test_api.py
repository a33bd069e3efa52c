"""The Python API a notebook uses (issue 13): scenarios in, DataFrames out."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import mission
from mission.metrics import modified_auc


def test_load_scenario_from_every_kind_of_source(smoke_path):
    from_file = mission.load_scenario(smoke_path)
    assert mission.load_scenario(from_file) is from_file
    assert mission.load_scenario({"name": "x", "seed": 3}).seed == 3
    assert mission.load_scenario(None) == mission.Scenario()
    with pytest.raises(mission.ScenarioError, match=r"^sede=3: unknown key; did you mean 'seed'\?"):
        mission.load_scenario({"sede": 3})


def test_replace_changes_fields_by_dotted_path_and_validates_them(smoke_path):
    s = mission.load_scenario(smoke_path)
    t = s.replace(**{"thermal.oven.setpoint_C": 30, "stations[1].min_elevation_deg": 20, "mission.controllers": ["ha"]})
    assert t.thermal.oven.setpoint_C == 30.0 and t.stations[1].min_elevation_deg == 20.0
    assert t.mission.controllers == ("ha",)
    assert s.thermal.oven.setpoint_C != 30.0  # the original is untouched (frozen)
    with pytest.raises(mission.ScenarioError, match=r"unknown field 'setpint_C' in thermal.oven; did you mean 'setpoint_C'"):
        s.replace(**{"thermal.oven.setpint_C": 30})
    with pytest.raises(mission.ScenarioError, match=r"^power.capacity_Wh=-5.0: must be > 0"):
        s.replace(**{"power.capacity_Wh": -5})
    with pytest.raises(mission.ScenarioError, match=r"stations has 3 entries; index 7 is past its end"):
        s.replace(**{"stations[7].min_elevation_deg": 20})


def test_simulate_returns_dataframes_on_a_utc_index(smoke_path):
    s = mission.load_scenario(smoke_path).replace(**{"mission.orbits": 1})
    r = mission.simulate(s, controllers=["oracle"])
    assert list(r.summary.controller) == ["oracle"] and 0 < r.summary.uptime.iloc[0] <= 1
    assert isinstance(r.timeline.index, pd.DatetimeIndex) and str(r.timeline.index.tz) == "UTC"
    # t = 0 is the scenario's start (Micius reference night, orbit.start_utc) and the index follows time_s.
    assert r.timeline.index[0] == pd.Timestamp("2017-05-22T00:00:00Z") == r.start_utc
    step = (r.timeline.index[1] - r.timeline.index[0]).total_seconds()
    assert step == pytest.approx(r.timeline.time_s.iloc[1] - r.timeline.time_s.iloc[0])
    assert set(r.passes.columns) >= {"station", "rise_utc", "set_utc", "duration_s", "max_elevation_deg"}


def test_timeline_of_gives_one_controllers_samples_to_slice_by_time(smoke_path):
    r = mission.simulate(smoke_path, controllers=["oracle", "ha"], orbits=0.5)
    hour = r.start_utc + pd.Timedelta("30min")
    with pytest.raises(KeyError):  # why: the shared timeline has each time once per controller
        r.timeline.loc[:hour]
    ha = r.timeline_of("ha")
    assert ha.index.is_unique and ha.index.is_monotonic_increasing and "controller" not in ha
    first = ha.loc[:hour]
    assert len(first) == 31  # t = 0 and one sample per 60 s (mission.timeline_step_s) up to 30 min, both ends
    mine = r.timeline[r.timeline.controller == "ha"]
    assert np.array_equal(ha.pair_rate_rel.to_numpy(), mine.pair_rate_rel.to_numpy())
    assert r.controllers == ["oracle", "ha"]
    with pytest.raises(mission.MissionError, match=r"timeline_of\('sac'\): not flown in this run; choose from oracle, ha"):
        r.timeline_of("sac")


def test_benchmark_returns_trials_and_the_closed_form_auc(smoke_path):
    b = mission.benchmark(smoke_path, controllers=["oracle", "ha"], trials=4, seed=5)
    assert len(b.trials) == 8 and list(b.auc.controller) == ["oracle", "ha"]
    for name, g in b.trials.groupby("controller"):
        # The AUC of each row equals the closed form of its own trials (DESIGN.md, "The metric").
        assert b.auc.set_index("controller").auc[name] == pytest.approx(modified_auc(g.time_to_align_s, 3600.0))
    assert np.isfinite(b.auc.auc).all()


def test_the_example_script_runs(root):
    proc = subprocess.run([sys.executable, "examples/notebook_api.py"], capture_output=True, text=True, timeout=300, cwd=root)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "samples in the first 6 h" in proc.stdout and "auc" in proc.stdout


def test_an_output_folder_holds_one_run_from_the_api_too(tmp_path, smoke_path):
    out = tmp_path / "run"
    r = mission.simulate(smoke_path, controllers=["oracle"], orbits=0.3, out=out)
    assert (out / "summary.csv").is_file() and len(r.summary) == 1
    with pytest.raises(mission.MissionError, match="already holds the outputs of another run"):
        mission.simulate(smoke_path, controllers=["oracle"], orbits=0.3, out=out)
