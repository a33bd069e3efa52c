"""The mount's disturbances: exact OU steps, the stationary spread, the stage's travel, named random streams."""

import dataclasses

import numpy as np
import pandas as pd
import pytest

from mission.disturbances import (
    DisturbanceConfig,
    Mount,
    VibrationEvent,
    clamp_to_travel,
    displacement,
    eclipse_exit_knock,
    poisson_gap_s,
    stationary_sigma_um,
)
from mission.engine import orbit_for, run_mission
from mission.scenario import load_scenario, scenario_from_dict
from mission.source.bench import Stage
from mission.streams import CREEP, event_stream, stream

SMOKE = load_scenario("scenarios/smoke.yaml")
PERIOD_S = 5668.75  # leo's orbital period (SGP4 mean motion of the Micius TLE) [s]


# --- the exact Ornstein-Uhlenbeck step ----------------------------------------------------------


def _creep_path(cfg: DisturbanceConfig, grid_s: float, n: int, seed: int = 1) -> np.ndarray:
    """The mount's creep (no knocks) at its own grid points 0, grid_s, ..., (n - 1) grid_s [um]."""
    mount = Mount(cfg, np.random.default_rng(seed), grid_s)
    return np.array([mount.creep_at(k * grid_s) for k in range(n)])


@pytest.mark.parametrize("dt_over_tau", [1e-3, 0.3, 1.0, 3.0])
def test_one_step_of_the_mount_has_the_exact_ou_moments(dt_over_tau):
    """Given x, the next grid sample has mean x exp(-dt/tau) and variance sigma^2 (1 - exp(-2 dt/tau))
    (Gardiner, Stochastic Methods, eq. 3.8.90): the regression of each sample on the one before."""
    cfg = DisturbanceConfig(relaxation_time_h=10.0, creep_lateral_sigma_um=3.0, creep_axial_sigma_um=40.0)
    dt = dt_over_tau * cfg.tau_s
    n = 60_000
    x = _creep_path(cfg, dt, n)
    a = np.exp(-dt_over_tau)
    sigma = np.array([3.0, 3.0, 40.0])
    for j in range(3):
        prev, nxt = x[:-1, j], x[1:, j]
        slope = float(np.dot(prev, nxt) / np.dot(prev, prev))  # the OU mean is a x (through the origin)
        resid = nxt - a * prev
        var = sigma[j] ** 2 * -np.expm1(-2 * dt_over_tau)
        # Five standard errors of the slope and of the residual variance (normal: var * sqrt(2 / n)).
        assert abs(slope - a) < 5 * np.sqrt(var / np.dot(prev, prev)) + 1e-12
        assert abs(resid.var() - var) < 5 * var * np.sqrt(2 / n)


def test_the_creep_starts_aligned_and_is_linear_between_its_samples():
    cfg = DisturbanceConfig(relaxation_time_h=1.0, creep_lateral_sigma_um=5.0, creep_axial_sigma_um=5.0)
    mount = Mount(cfg, np.random.default_rng(2), 30.0)
    assert np.array_equal(mount.creep_at(0.0), np.zeros(3))
    x30, x60 = mount.creep_at(30.0), mount.creep_at(60.0)
    np.testing.assert_allclose(mount.creep_at(40.0), x30 + (x60 - x30) / 3.0, rtol=0, atol=1e-12)


def poisson_knocks(event: VibrationEvent, rng: np.random.Generator, duration_s: float) -> list[tuple[float, np.ndarray]]:
    """Every knock ``(t_s, dxyz)`` of a Poisson kind in ``[0, duration_s)``, drawn in the order the mission's process
    draws them (:func:`mission.engine.processes.poisson_vibration`: gap, knock, gap, ...)."""
    out: list[tuple[float, np.ndarray]] = []
    t = poisson_gap_s(event, rng)
    while t < duration_s:
        out.append((t, displacement(event, rng)))
        t += poisson_gap_s(event, rng)
    return out


# --- bounded: the stationary spread -------------------------------------------------------------


def _mount_path(cfg: DisturbanceConfig, seed: int, days: float, sample_s: float = 60.0) -> np.ndarray:
    """The mount's offset every ``sample_s`` over a continuous run: knocks from each event's stream, one exit per orbit."""
    total = days * 86400.0
    knocks = []
    for e in cfg.events:
        rng = stream(seed, event_stream(e.name))
        if e.trigger == "poisson":
            knocks += poisson_knocks(e, rng, total)
        else:
            for k in range(int(total // PERIOD_S)):
                d = eclipse_exit_knock(e, rng)
                if d is not None:
                    knocks.append(((k + 0.6) * PERIOD_S, d))
    knocks.sort(key=lambda kd: kd[0])
    mount = Mount(cfg, stream(seed, CREEP), 30.0)
    t = np.arange(0.0, total, sample_s)
    out = np.empty((t.size, 3))
    j = 0
    for i, ti in enumerate(t):
        while j < len(knocks) and knocks[j][0] <= ti:
            mount.knock(*knocks[j])
            j += 1
        out[i] = mount.offset_at(ti)
    return out


def test_thirty_day_spread_matches_the_analytic_stationary_value():
    """A 30-day continuous run of creep + knocks against Campbell's theorem (Rice 1944): within 15 % per axis.

    tau = 2 h gives 360 relaxation times in 30 days: over 12 seeds the measured/analytic ratio
    scattered by 2-3 % per axis (so 15 % is five of those), while a missing factor 1/2 in the
    knock term would be off by 30-40 %.
    """
    cfg = DisturbanceConfig(
        events=(VibrationEvent("dump", "poisson", 48.0, 1.0, 4.0, 60.0), VibrationEvent("snap", "eclipse_exit", 0.0, 0.5, 3.0, 50.0)),
        relaxation_time_h=2.0,
        creep_lateral_sigma_um=5.0,
        creep_axial_sigma_um=20.0,
    )
    path = _mount_path(cfg, seed=2026, days=30.0)
    expected = stationary_sigma_um(cfg, eclipse_exits_per_day=86400.0 / PERIOD_S)
    # By hand, var = sigma_c^2 + (tau/2) sum r s^2 with tau/2 = 3600 s, r = 48/86400 /s and 0.5/5668.75 /s:
    # lateral 25 + 3600 (5.556e-4 * 16 + 8.820e-5 * 9) = 59.86 um^2; axial 400 + 3600 (2.000 + 0.2205) = 8394 um^2.
    assert expected == pytest.approx([7.737, 7.737, 91.62], rel=1e-3)
    np.testing.assert_allclose(path.std(axis=0), expected, rtol=0.15)
    assert np.all(np.abs(path.mean(axis=0)) < 0.15 * expected)


def test_the_default_mount_stays_inside_the_stage_travel_for_thirty_days():
    """The leo defaults (tau = 12 h): the axial spread is ~210 um, the near end of the travel 1,380 um from Z0."""
    cfg = DisturbanceConfig()
    sigma = stationary_sigma_um(cfg, eclipse_exits_per_day=86400.0 / PERIOD_S)
    # By hand, tau/2 = 6 h = 0.25 day: lateral 4 + 0.25 (4 * 25 + 0.3 * 225 + 0.3 * 15.24 * 36) = 87.0 um^2,
    # axial 4 + 0.25 (4 * 150^2 + 0.3 * 400^2 + 0.3 * 15.24 * 100^2) = 45,935 um^2.
    assert sigma == pytest.approx([9.33, 9.33, 214.3], rel=1e-3)
    path = _mount_path(cfg, seed=7, days=30.0, sample_s=300.0)
    assert np.hypot(path[:, 0], path[:, 1]).max() < 500.0 and -1380.0 < path[:, 2].min() and path[:, 2].max() < 2420.0


def test_the_mount_gives_the_same_offset_however_it_is_asked():
    """Common random numbers across controllers: the offset at t does not depend on the times asked before."""
    cfg = DisturbanceConfig(relaxation_time_h=3.0, creep_lateral_sigma_um=4.0)
    regular, irregular = Mount(cfg, stream(5, CREEP), 30.0, block=64), Mount(cfg, stream(5, CREEP), 30.0, block=64)
    times = np.arange(0.0, 20_000.0, 30.0)
    for t in np.sort(np.random.default_rng(0).uniform(0, 20_000.0, 50)):
        irregular.offset_at(t)
    irregular.offset_at(19_990.0)
    fresh = Mount(cfg, stream(5, CREEP), 30.0, block=64)
    assert np.array_equal(fresh.offset_at(times[-1]), irregular.offset_at(times[-1]))
    assert np.array_equal(np.array([regular.offset_at(t) for t in times])[-1], fresh.offset_at(times[-1]))
    # A knock relaxes as exp(-t/tau) on top of the creep.
    k, calm = Mount(cfg, stream(5, CREEP), 30.0), Mount(cfg, stream(5, CREEP), 30.0)
    k.knock(600.0, np.array([0.0, 0.0, 100.0]))
    assert (k.offset_at(600.0 + cfg.tau_s) - calm.offset_at(600.0 + cfg.tau_s))[2] == pytest.approx(100 * np.exp(-1.0), rel=1e-9)


def test_the_creep_is_the_first_order_recursion_that_lfilter_runs():
    """The creep samples equal scipy.signal.lfilter's x[n] = e[n] + a x[n-1] (run block by block) bit for bit."""
    from scipy.signal import lfilter

    cfg = DisturbanceConfig(relaxation_time_h=2.0, creep_lateral_sigma_um=3.0, creep_axial_sigma_um=7.0)
    mount = Mount(cfg, stream(9, CREEP), 30.0, block=50)
    ours = np.vstack([mount._samples(k)[1:] for k in range(4)])
    rng, last, ref = stream(9, CREEP), np.zeros(3), []
    a, b = np.exp(-30.0 / cfg.tau_s), np.sqrt(-np.expm1(-60.0 / cfg.tau_s))  # Gillespie 1996, eq. 1.3
    for _ in range(4):  # one filter per block, started from the block before (zi = a x[-1])
        noise = rng.standard_normal((50, 3)) * (b * np.array([3.0, 3.0, 7.0]))
        ref.append(lfilter([1.0], [1.0, -a], noise, axis=0, zi=(a * last)[None, :])[0])
        last = ref[-1][-1]
    assert np.array_equal(ours, np.vstack(ref))


# --- the stage's travel ------------------------------------------------------------------------


def test_an_optimum_beyond_the_travel_rests_on_the_end_stop():
    stage = Stage(r_max_um=500.0, z_min_um=200.0, z_max_um=4000.0, speed_um_per_s=50.0, settle_s=0.5)
    inside, held = clamp_to_travel(np.array([30.0, -40.0, 100.0]), 1580.0, stage)
    assert not held and np.array_equal(inside, [30.0, -40.0, 100.0])
    out, held = clamp_to_travel(np.array([600.0, 800.0, -2000.0]), 1580.0, stage)
    assert held and np.hypot(out[0], out[1]) == pytest.approx(500.0) and out[0] / out[1] == pytest.approx(0.75)
    assert 1580.0 + out[2] == 200.0
    assert clamp_to_travel(np.array([0.0, 0.0, 3000.0]), 1580.0, stage)[0][2] == 4000.0 - 1580.0


def test_the_mission_holds_the_optimum_inside_the_stage_travel():
    huge = scenario_from_dict(
        {
            "seed": 3,
            "mission": {"orbits": 1, "controllers": ["oracle"], "timeline_step_s": 30.0},
            "disturbances": {"events": [{"name": "kick", "rate_per_day": 200.0, "lateral_sigma_um": 400.0, "axial_sigma_um": 3000.0}]},
        }
    )
    res = run_mission(huge, "oracle", seed=3, orbits=1)
    tl = pd.DataFrame(res.timeline)
    stage, z0 = huge.bench.stage, 1580.0
    assert res.summary["travel_held_s"] > 0
    assert np.hypot(tl.optimum_dx_um, tl.optimum_dy_um).max() <= stage.r_max_um + 1e-9
    assert (tl.optimum_dz_um + z0).min() >= stage.z_min_um - 1.0 and (tl.optimum_dz_um + z0).max() <= stage.z_max_um + 1.0


# --- named random streams ------------------------------------------------------------------------

ORBIT = orbit_for(SMOKE, 3)


def _vibrations(plain: dict, controller: str = "ha") -> pd.DataFrame:
    sc = scenario_from_dict(plain)
    return pd.DataFrame(run_mission(sc, controller, seed=11, orbits=3, orbit=ORBIT).vibrations)


def _events(**changes) -> list[dict]:
    events = [dataclasses.asdict(e) for e in DisturbanceConfig().events]
    events[0]["rate_per_day"] = 40.0  # enough knocks in three orbits to compare
    events[1]["rate_per_day"] = 20.0
    for i, fields in changes.items():
        events[int(i[1:])].update(fields)
    return events


def test_changing_one_event_leaves_every_other_realisation_identical():
    base = {"mission": {"orbits": 3, "controllers": ["ha"]}, "disturbances": {"events": _events()}}
    a = _vibrations(base)
    b = _vibrations({**base, "disturbances": {"events": _events(e1={"lateral_sigma_um": 0.0, "axial_sigma_um": 0.0})}})
    for name in ("wheel_desaturation", "eclipse_exit_snap"):
        x, y = a[a.event == name].reset_index(drop=True), b[b.event == name].reset_index(drop=True)
        assert len(x) > 0
        pd.testing.assert_frame_equal(x, y, check_exact=True)
    # The changed event keeps its times; its sigma 0 still drew its normals (sizes 0, nothing skipped).
    x, y = a[a.event == "thruster_firing"], b[b.event == "thruster_firing"]
    assert len(x) > 0 and list(x.time_s) == list(y.time_s) and (y[["dx_um", "dy_um", "dz_um"]] == 0).all().all()
    # The stream is named by the event: listing the events in another order changes nothing.
    c = _vibrations({**base, "disturbances": {"events": _events()[::-1]}})
    pd.testing.assert_frame_equal(
        a.sort_values(["time_s", "event"]).reset_index(drop=True), c.sort_values(["time_s", "event"]).reset_index(drop=True), check_exact=True
    )


def test_every_controller_faces_the_same_vibration_table():
    plain = {"mission": {"orbits": 3, "controllers": ["ha"]}, "disturbances": {"events": _events()}}
    tables = {c: _vibrations(plain, c) for c in ("ha", "oracle", "model", "spsa")}
    assert len(tables["ha"]) > 3
    for c, t in tables.items():
        pd.testing.assert_frame_equal(t, tables["ha"], check_exact=True, obj=c)
