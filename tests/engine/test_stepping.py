"""The batch stepping of the engine against the 30-s reference (one SimPy event per step).

Both steppings take the same backward-Euler steps of ``mission.step_s`` on the same orbit
samples with the same random streams; the batch one only takes them later, when the state is
read. The issue's tolerance (0.05 K, 0.002 uptime over a day) is what a faster engine may
cost; this one costs nothing, so the comparison is to rounding.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from mission.engine import orbit_for, run_mission
from mission.scenario import load_scenario, scenario_from_dict
from mission.schema import to_plain

SCENARIOS = sorted(p.stem for p in Path("scenarios").glob("*.yaml"))
TEMPS = ("structure_C", "bench_C", "oven_C")


@pytest.mark.parametrize("name", SCENARIOS)
def test_batch_stepping_matches_the_reference_over_a_day(name):
    sc = load_scenario(f"scenarios/{name}.yaml")
    orbit = orbit_for(sc, 15)
    ref = run_mission(sc, "oracle", orbits=15, orbit=orbit, stepping="reference")
    new = run_mission(sc, "oracle", orbits=15, orbit=orbit, stepping="batch")
    a, b = pd.DataFrame(ref.timeline), pd.DataFrame(new.timeline)
    assert len(a) == len(b) > 1000 and (a.time_s == b.time_s).all()
    for col in TEMPS:
        assert np.max(np.abs(a[col] - b[col])) <= 1e-9  # K (the issue allows 0.05 K)
    assert abs(ref.summary["uptime"] - new.summary["uptime"]) <= 1e-12  # (the issue allows 0.002)
    assert ref.summary["recalibrations"] == new.summary["recalibrations"] >= 1
    for key in ("pass_time_s", "pairs_delivered_in_passes", "heater_energy_Wh", "alignment_energy_Wh", "min_state_of_charge"):
        assert new.summary[key] == pytest.approx(ref.summary[key], rel=1e-12, abs=1e-12), key


def test_batch_stepping_matches_the_reference_with_a_searching_controller():
    """HA reads the bench at every request, windows close at the floor, the heater is shed and restored."""
    plain = to_plain(load_scenario("scenarios/power_starved.yaml"))
    plain["power"]["initial_soc"] = 0.27  # just above the shed level: eclipses shed it, sunlight restores it
    plain["power"]["heater_shed_soc"] = 0.26
    sc = scenario_from_dict(plain)
    orbit = orbit_for(sc, 6)
    ref = run_mission(sc, "ha", orbits=6, orbit=orbit, stepping="reference")
    new = run_mission(sc, "ha", orbits=6, orbit=orbit, stepping="batch")
    for key, value in ref.summary.items():
        if isinstance(value, float):
            assert new.summary[key] == pytest.approx(value, rel=1e-12, abs=1e-12, nan_ok=True), key
        else:
            assert new.summary[key] == value, key
    assert pd.DataFrame(ref.recalibrations).equals(pd.DataFrame(new.recalibrations))
    a, b = pd.DataFrame(ref.timeline), pd.DataFrame(new.timeline)
    for col in TEMPS + ("heater_W", "state_of_charge", "pair_rate_rel"):
        assert np.max(np.abs(a[col] - b[col])) <= 1e-9, col
    heater = b["heater_W"]
    assert (heater == 0).sum() > 10 and (heater > 0).sum() > 10  # shed and restored within batches
    modes = pd.DataFrame(new.timeline)["mode"]
    assert (modes == "aligning").any() and (pd.DataFrame(ref.timeline)["mode"] == modes).all()


def test_unknown_stepping_is_refused():
    sc = load_scenario("scenarios/smoke.yaml")
    with pytest.raises(ValueError, match="stepping must be one of"):
        run_mission(sc, "oracle", orbits=0.1, stepping="rk4")
