"""The engine flies the physics functions that the unit tests pin (issue 19).

Each case swaps one pinned physics function, as the engine's subsystem imports it, for a changed
one and checks that a short mission moves the way the change demands: a bug in that function
would show in every mission, so its unit tests guard the code that flies.
"""

import pytest

from mission.engine import orbit_for, run_mission
from mission.scenario import load_scenario

SC = load_scenario("scenarios/leo.yaml")
ORBIT = orbit_for(SC, 3)


def _run():
    return run_mission(SC, "oracle", orbits=3, orbit=ORBIT).summary


BASE = _run()


def test_the_array_output_is_power_solar_power_W(monkeypatch):
    import mission.engine.power_system as ps

    monkeypatch.setattr(ps, "solar_power_W", lambda sunlit, cfg, *geometry: 0.0)  # a dead array
    dark = _run()
    # 65 W of platform and payload for ~4.7 h from a 200 Wh battery at 90 %: it must run far lower.
    assert dark["min_state_of_charge"] < BASE["min_state_of_charge"] - 0.5


def test_the_bench_offset_is_thermal_fibre_offset_um(monkeypatch):
    import mission.engine.payload as pl

    real = pl.fibre_offset_um
    base = run_mission(SC, "oracle", orbits=3, orbit=ORBIT).timeline
    monkeypatch.setattr(pl, "fibre_offset_um", lambda t, ref, k: (real(t, ref, k)[0] + 60.0, *real(t, ref, k)[1:]))
    moved = run_mission(SC, "oracle", orbits=3, orbit=ORBIT).timeline
    # the optimum sits 60 um further along x at every sample (to the bench's own tiny temperature
    # differences: 0.4 um/K times millikelvin)
    shifts = [m["optimum_dx_um"] - b["optimum_dx_um"] for m, b in zip(moved, base)]
    assert len(shifts) > 100 and min(shifts) > 59.9 and max(shifts) < 60.1


def test_the_loads_heat_is_power_node_dissipation_W(monkeypatch):
    import mission.engine.power_system as ps

    real = ps.node_dissipation_W
    monkeypatch.setattr(ps, "node_dissipation_W", lambda cfg, b, a=0.0: (real(cfg, b, a)[0] + 100.0, real(cfg, b, a)[1]))
    hot = run_mission(SC, "oracle", orbits=3, orbit=ORBIT).timeline
    monkeypatch.undo()
    cold = run_mission(SC, "oracle", orbits=3, orbit=ORBIT).timeline
    # 100 W more into the structure for 4.7 h warms it by many kelvin (62.7 kJ/K: ~1.4 K per 15 min,
    # tau ~ 4 h before the extra radiation balances it: ~15 K)
    assert hot[-1]["structure_C"] > cold[-1]["structure_C"] + 5.0


def test_the_pair_rate_is_the_crystal_brightness(monkeypatch):
    from mission.source.crystal import Crystal

    real = Crystal.brightness_rel_scalar
    monkeypatch.setattr(Crystal, "brightness_rel_scalar", lambda self, t: 0.5 * real(self, t))
    dimmed = _run()
    # half the brightness: the pairs delivered in passes halve (the oracle keeps the coupling at its peak)
    assert dimmed["pairs_delivered_in_passes"] == pytest.approx(0.5 * BASE["pairs_delivered_in_passes"], rel=0.05)
