"""The pre-pass check (schedule.prepass_check): one count before each pass, a recalibration if low, within the budgets."""

import pytest

from mission.engine.run import orbit_for, run_mission
from mission.scenario import load_scenario

from ..conftest import ROOT

ORBITS = 4.0


@pytest.fixture(scope="module")
def smoke():
    sc = load_scenario(ROOT / "scenarios" / "smoke.yaml")
    return sc, orbit_for(sc, ORBITS)


def test_a_low_prepass_count_recalibrates_before_the_pass(smoke):
    sc, orbit = smoke
    # fraction 1: every count is below the prediction (the coupling is never exactly at its peak)
    on = sc.replace(**{"schedule.prepass_check": True, "schedule.prepass_fraction": 1.0})
    res = run_mission(on, "ha", sc.seed, ORBITS, orbit, timeline=False)
    pre = [r for r in res.recalibrations if r["trigger"] == "pre-pass"]
    assert pre, "a pre-pass recalibration should have been asked for"
    starts = sorted(p.start_s for p in orbit.passes)
    s = on.schedule
    for r in pre:
        nxt = min(t for t in starts if t > r["start_s"])
        assert nxt - s.prepass_lead_s - 1e-6 <= r["start_s"] <= nxt - s.pass_guard_s  # asked for at the lead time
    for r in res.recalibrations:  # no window runs into a pass (the budgets hold)
        assert not any(p.start_s < r["end_s"] - 1e-6 and r["start_s"] < p.end_s for p in orbit.passes if r["windows"] == 1)
    off = run_mission(sc, "ha", sc.seed, ORBITS, orbit, timeline=False)
    assert not [r for r in off.recalibrations if r["trigger"] == "pre-pass"]


def test_a_check_that_never_fires_changes_nothing(smoke):
    # its counts draw from their own stream: the rest of the mission is the same to the bit
    sc, orbit = smoke
    quiet = sc.replace(**{"schedule.prepass_check": True, "schedule.prepass_fraction": 1e-9})
    a = run_mission(sc, "ha", sc.seed, ORBITS, orbit, timeline=False).summary
    b = run_mission(quiet, "ha", sc.seed, ORBITS, orbit, timeline=False).summary
    assert a.keys() == b.keys()
    assert all(a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]) for k in a)  # NaN (no recalibration) counts as equal
