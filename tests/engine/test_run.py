"""The mission engine: determinism, budgets, energy bookkeeping, windows that resume."""

import numpy as np
import pandas as pd
import pytest

from mission.engine import orbit_for, run_mission
from mission.scenario import load_scenario, scenario_from_dict

SMOKE = load_scenario("scenarios/smoke.yaml")
ORBIT = orbit_for(SMOKE, 3)


def _run(controller, scenario=SMOKE, orbits=3, seed=11):
    return run_mission(scenario, controller, seed=seed, orbits=orbits, orbit=ORBIT if scenario is SMOKE or orbits == 3 else None)


def test_same_seed_same_mission():
    a, b = _run("ha"), _run("ha")
    # Every field equal (a blank, NaN, in both counts as equal: the HA's handed_on_fraction).
    assert a.summary.keys() == b.summary.keys()
    assert all(x == y or (x != x and y != y) for x, y in zip(a.summary.values(), b.summary.values(), strict=True))
    assert pd.DataFrame(a.recalibrations).equals(pd.DataFrame(b.recalibrations))
    assert pd.DataFrame(a.timeline).equals(pd.DataFrame(b.timeline))
    c = _run("ha", seed=12)
    assert pd.DataFrame(c.vibrations).to_dict() != pd.DataFrame(a.vibrations).to_dict()


def test_every_controller_faces_the_same_disturbances():
    ha, oracle = _run("ha"), _run("oracle")
    assert ha.vibrations == oracle.vibrations and len(ha.vibrations) > 0
    # The oracle is the floor: it cannot lose more uptime than a real controller on the same mission.
    assert oracle.summary["uptime"] >= ha.summary["uptime"] - 1e-9
    assert oracle.summary["recalibrations"] >= 1


def test_alignment_energy_is_power_times_working_time():
    res = _run("ha")
    recal = pd.DataFrame(res.recalibrations)
    p = SMOKE.power.alignment_power_W
    # Each window's energy is P x its length; the battery was charged the same total.
    assert recal.energy_Wh.sum() == pytest.approx(res.summary["alignment_energy_Wh"], rel=1e-9, abs=1e-9)
    assert recal.energy_Wh.sum() >= p * recal.working_s.sum() / 3600 - 1e-9


def test_no_alignment_during_ground_passes():
    def overlap(allow, seed):
        sc = scenario_from_dict(
            {
                "seed": 7,
                "mission": {"orbits": 3, "controllers": ["ha"], "timeline_step_s": 30.0},
                "disturbances": {"creep_lateral_sigma_um": 20.0, "relaxation_time_h": 2.0},  # frequent recalibrations
                "schedule": {"align_during_passes": allow, "pass_guard_s": 0.0 if allow else 120.0},
            }
        )
        tl = pd.DataFrame(run_mission(sc, "ha", seed=seed, orbits=3, orbit=ORBIT).timeline)
        assert (tl["mode"] == "aligning").sum() > 0 and tl.in_pass.sum() > 0
        return int((tl.in_pass & (tl["mode"] == "aligning")).sum())

    # Whether a seed's recalibrations meet one of the few passes of 3 orbits is chance: over several seeds, none
    # aligns in a pass when it may not, and at least one does when the budget allows it.
    seeds = (11, 12, 13, 14, 15, 16)
    assert all(overlap(False, s) == 0 for s in seeds)
    assert any(overlap(True, s) > 0 for s in seeds)


def test_windows_that_run_out_resume_where_they_stopped():
    short = scenario_from_dict({"mission": {"orbits": 3, "controllers": ["ha"]}, "seed": 7, "schedule": {"max_window_s": 60.0}})
    res = run_mission(short, "ha", seed=11, orbits=3, orbit=ORBIT)
    multi = [r for r in res.recalibrations if r["windows"] > 1]
    assert multi, "with 60 s windows the heuristic's 120 s verification alone needs a second window"
    # Working time is the controller's own time, not the wait between windows.
    assert all(r["working_s"] <= r["end_s"] - r["start_s"] + 1e-6 for r in multi)
    assert any(r["aligned"] for r in multi)


def test_power_starved_satellite_sheds_the_heater_and_waits():
    starved = scenario_from_dict(
        {
            "seed": 7,
            "mission": {"orbits": 3, "controllers": ["ha"]},
            "power": {"array_area_m2": 0.25, "initial_soc": 0.35, "min_soc": 0.3, "heater_shed_soc": 0.2},
        }
    )
    res = run_mission(starved, "ha", seed=11, orbits=3, orbit=ORBIT)
    tl = pd.DataFrame(res.timeline)
    assert tl.state_of_charge.min() >= 0.0 and tl.state_of_charge.max() <= 1.0
    # The shedding decision reads the charge before each step: look where it was low already.
    shed = tl[(tl.state_of_charge <= 0.2) & (tl.state_of_charge.shift(1) <= 0.2)]
    assert len(shed) > 0 and (shed.heater_W == 0).all()
    # Off its set point the crystal leaves phase matching: brightness falls by more than 5 %.
    assert tl.brightness_rel.min() < 0.95 * tl.brightness_rel.max()
    assert res.summary["min_state_of_charge"] < 0.3


def test_uptime_agrees_with_the_timeline():
    res = _run("ha")
    tl = pd.DataFrame(res.timeline)
    # The summary integrates every 30 s step; the timeline samples every 60 s: agree within 3 %.
    assert (tl.pair_rate_rel >= 0.9).mean() == pytest.approx(res.summary["uptime"], abs=0.03)
    assert set(tl["mode"]) <= {"nominal", "aligning", "waiting"}


def test_windows_close_when_the_charge_reaches_the_floor():
    # A battery so small that an hour of alignment would empty it: windows must stop at the floor.
    tight = scenario_from_dict(
        {
            "seed": 7,
            "mission": {"orbits": 3, "controllers": ["spsa"]},
            "power": {"capacity_Wh": 20, "initial_soc": 0.9, "min_soc": 0.5, "alignment_power_W": 400},
            "schedule": {"max_window_s": 3600, "max_alignment_s_per_orbit": 5000},
        }
    )
    res = run_mission(tight, "ha", seed=11, orbits=3, orbit=ORBIT)
    tl = pd.DataFrame(res.timeline)
    aligning = tl[tl["mode"] == "aligning"]
    # One 30 s step of 400 W is 3.3 Wh = 17 % of the battery: the floor holds within about one step.
    assert len(aligning) > 0 and aligning.state_of_charge.min() >= 0.5 - 0.2
    assert any(r["windows"] > 1 for r in res.recalibrations)  # closed at the floor, resumed later


def test_the_mission_aligns_to_its_own_target_above_the_uptime_threshold():
    # issue 10: the mission's success rule (schedule.alignment_target, 0.95) sits above the uptime threshold
    # (0.90), while the benchmark keeps the paper's 90 %. An oracle mission's recalibrations end on readings at
    # or above the target, so every one of them leaves the source above the uptime threshold.
    import simpy

    from mission.controllers.registry import make_controller
    from mission.engine.alignment import Recalibrator
    from mission.engine.satellite import Satellite
    from mission.scenario import load_scenario
    from mission.source.model import SourceModel

    sc = load_scenario("scenarios/smoke.yaml")
    assert sc.schedule.alignment_target == 0.95 and sc.benchmark.success_fraction == 0.9
    orbit = orbit_for(sc, 1)
    sat = Satellite(simpy.Environment(), sc, orbit, SourceModel.from_config(sc.source, sc.bench), 1, orbit.period_s)
    recal = Recalibrator(sat, make_controller("oracle", sc), np.random.default_rng(0))
    task = recal._task()
    assert task.success_fraction == 0.95 and task.target_rate_hz == pytest.approx(0.95 * recal.predicted_max_rate_hz())
    lower = sc.replace(**{"schedule.alignment_target": 0.9})
    # 30 orbits: with the 62.7-kJ/K structure (issue 20) the first 15 hold only 4 recalibrations, which
    # happened to give the same uptime for both targets
    a = run_mission(sc, "ha", orbits=30).summary
    b = run_mission(lower, "ha", orbits=30).summary
    assert a["uptime"] > b["uptime"]  # stopping above the threshold keeps the source above it for longer


def test_a_timeline_row_carries_the_state_at_its_own_time():
    # issue 9: a row used to carry the state at the end of a 30 s step but the time of its start. Now the
    # first row is the initial state at t = 0 and each later one the state at the end of the step it closes.
    import simpy

    from mission.engine.satellite import Satellite
    from mission.source.model import SourceModel

    sc = load_scenario("scenarios/smoke.yaml")
    orbit = orbit_for(sc, 1)
    env = simpy.Environment()
    sat = Satellite(env, sc, orbit, SourceModel.from_config(sc.source, sc.bench), 1, 3600.0)
    first = dict(sat.recorder.timeline[0])
    env.run(until=3600.0)
    sat.sync(3600.0)
    assert first["time_s"] == 0.0 and first["oven_C"] == pytest.approx(sc.thermal.initial.oven_C)
    last = sat.recorder.timeline[-1]
    assert last["time_s"] == 3600.0  # a multiple of timeline_step_s (60 s) and the end of the last step
    assert last["oven_C"] == sat.thermal.state.oven_C and last["state_of_charge"] == sat.power.battery.soc
    times = [row["time_s"] for row in sat.recorder.timeline]
    assert times == [60.0 * k for k in range(61)]


def test_an_orbit_that_decays_mid_mission_is_refused_before_it_flies():
    # issue 12: only t = 0 was checked; a TLE that re-enters (an absurd drag term at ~250 km) flew on as NaNs.
    from sgp4.io import compute_checksum

    from mission.errors import ScenarioError
    from mission.orbit.config import MICIUS_TLE_LINE1, MICIUS_TLE_LINE2

    l1 = MICIUS_TLE_LINE1[:53] + "+99999-1" + MICIUS_TLE_LINE1[61:68]
    l2 = MICIUS_TLE_LINE2[:52] + "16.30000000" + MICIUS_TLE_LINE2[63:68]
    sc = scenario_from_dict({"orbit": {"tle_line1": l1 + str(compute_checksum(l1)), "tle_line2": l2 + str(compute_checksum(l2))}})
    with pytest.raises(
        ScenarioError,
        match=r"^orbit\.tle_line2=.*SGP4 cannot carry the orbit through the mission: it fails or "
        r"falls below 100 km after",
    ):
        orbit_for(sc, 60)


def test_pass_time_is_the_exact_union_of_the_passes_not_whole_steps():
    # issue 9: pass time was counted in 30 s steps. It is now the time some station sees the satellite, the
    # stations' overlapping passes counted once: checked against the union of the pass intervals, to a microsecond.
    sc = load_scenario("scenarios/leo.yaml")
    orbit = orbit_for(sc, 15)
    duration = 15 * orbit.period_s
    union, edge = 0.0, 0.0
    for start, end in sorted((p.start_s, min(p.end_s, duration)) for p in orbit.passes if p.start_s < duration):
        start = max(start, edge)
        if end > start:
            union, edge = union + end - start, end
    summary = run_mission(sc, "oracle", orbits=15, orbit=orbit).summary
    assert summary["pass_time_s"] == pytest.approx(union, abs=1e-6)
    assert union % 30.0 != 0.0  # not a whole number of 30 s steps


def test_a_recalibration_delayed_by_the_battery_starts_from_the_crystal_of_its_window():
    # On power_starved a recalibration asked for while the battery is below the window floor waits, and with
    # the heater shed the crystal is cold at the request (c_max ~ 7 % of the warm one) but warm again when the
    # window opens. The controller used to start with the request's c_max: the model-based fit, 15x off in
    # amplitude, settled on the wrong lateral point and spent its hour (and 15 Wh) walking z. Seed 0 had
    # such an attempt 2.7 days in (seed 1 since issue 20's physics: seed 0's requests now all find the oven
    # warm); every attempt now aligns, each well inside its hour.
    sc = load_scenario("scenarios/power_starved.yaml")
    res = run_mission(sc, "model", seed=1, orbits=45)
    recs = pd.DataFrame(res.recalibrations)
    assert (recs.start_oven_C < 20).any(), "some requests come with the heater shed (the case under test)"
    assert recs.aligned.all() and recs.working_s.max() < 600
