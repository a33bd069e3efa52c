"""The network over realistic LEO orbits: the structure's swing, the bench's drift and the
oven holding (or losing) its set point."""

import numpy as np
import pytest

from mission.constants import STEFAN_BOLTZMANN_W_PER_M2_K4
from mission.constants import ZERO_CELSIUS_K as ZERO_C_K
from mission.schema import parse
from mission.thermal import ThermalConfig, ThermalNetwork, fibre_offset_um
from mission.thermal.loads import sun_tracking_terms_W

tenth_of_a_kelvin = 0.1
one_kelvin = 1.0

PERIOD_S = 94.5 * 60  # Micius, ~500 km (shared/reference/micius.md)
ECLIPSE_S = 35 * 60  # longest eclipse at 500 km, beta ~ 0
DT_S = 30.0  # the mission's step


def square_orbit(t_s, ramp_s=8.0):
    """Sunlit fraction: sunlit, then eclipse, with linear penumbra ramps of ~8 s (the sun's
    0.53 deg disc crossed at the orbital rate of 0.064 deg/s)."""
    phase = np.mod(t_s, PERIOD_S)
    sunlit_end = PERIOD_S - ECLIPSE_S
    return np.clip((sunlit_end - phase) / ramp_s + 0.5, 0.0, 1.0) * np.clip(phase / ramp_s + 0.5, 0.0, 1.0)


def run(orbits=20, **sections):
    cfg = parse(ThermalConfig, sections, "thermal")
    t = np.arange(0.0, orbits * PERIOD_S, DT_S)
    out = ThermalNetwork(cfg).simulate(t, square_orbit(t))
    last = t >= t[-1] - PERIOD_S
    return cfg, t, out, last


@pytest.fixture(scope="module")
def default_run():
    return run()


def test_structure_swing_within_published_leo_range(default_run):
    cfg, _, out, last = default_run
    s = out["structure_C"][last]
    # Published envelope for LEO small-satellite outer panels: -44.8 to +56.9 degC over the
    # hot and cold cases of STEP Cube Lab (Kim et al., Int. J. Aerospace Eng. 2016, 4213189,
    # Table 10). A ~100-kg body swings far less than a 1.3-kg CubeSat, inside that envelope.
    assert -45.0 <= s.min() and s.max() <= 57.0
    # Inside the orbit's two equilibria (full-sun 16.3 degC, eclipse -52.1 degC).
    assert -52.1 < s.min() and s.max() < 16.3
    # The swing of a linearised RC node under a square load of amplitude dQ (sun + albedo),
    # on for t1 and off for t2, in its periodic state:
    # dT = (dQ / G) (1 - e^(-t1/tau)) (1 - e^(-t2/tau)) / (1 - e^(-P/tau)), tau = C / G,
    # G = 4 eps sigma A T^3 at the orbit's mean temperature (and the 0.5 W/K to the bench).
    st = cfg.structure
    per_sun_W, _ = sun_tracking_terms_W(cfg)
    t_mean_K = s.mean() + ZERO_C_K
    g = 4 * st.emissivity * STEFAN_BOLTZMANN_W_PER_M2_K4 * st.area_m2 * t_mean_K**3
    tau = st.heat_capacity_J_per_K / g
    t1, t2 = PERIOD_S - ECLIPSE_S, ECLIPSE_S
    analytic_K = per_sun_W / g * (1 - np.exp(-t1 / tau)) * (1 - np.exp(-t2 / tau)) / (1 - np.exp(-PERIOD_S / tau))
    assert 4.0 * one_kelvin < analytic_K < 8.0 * one_kelvin  # the 62.7-kJ/K bus: a few kelvin per orbit
    assert s.max() - s.min() == pytest.approx(analytic_K, rel=0.1)


def test_orbit_reaches_a_periodic_state(default_run):
    _, t, out, _ = default_run
    n = int(round(PERIOD_S / DT_S))
    means = [out["structure_C"][-(k + 1) * n : len(t) - k * n].mean() for k in range(2)]
    assert abs(means[0] - means[1]) < tenth_of_a_kelvin


def test_bench_filters_the_structure_and_moves_the_fibre(default_run):
    cfg, _, out, last = default_run
    s, b = out["structure_C"][last], out["bench_C"][last]
    assert b.max() - b.min() < 0.25 * (s.max() - s.min())
    dx, _, dz = fibre_offset_um(b, cfg.bench.reference_C, cfg.bench.expansion_um_per_K)
    # A bench swing of a couple of kelvin moves the fibre by ~1 um laterally per orbit.
    assert 0.1 < dx.max() - dx.min() < 5.0
    assert dz.max() - dz.min() == pytest.approx(3 * (dx.max() - dx.min()), rel=1e-9)


def test_oven_holds_setpoint_while_heater_not_saturated(default_run):
    cfg, _, out, last = default_run
    assert not out["heater_saturated"][last].any()
    dev = np.abs(out["oven_C"][last] - cfg.oven.setpoint_C)
    assert dev.max() < tenth_of_a_kelvin
    assert out["heater_W"][last].max() < cfg.oven.max_power_W


@pytest.mark.parametrize(
    "max_power_W, min_drop_K",
    [
        # Holding 28 degC against the bench needs 0.63-0.73 W over the orbit (default run):
        (0.7, 0.2),  # saturates in the cold half of the orbit only
        (0.5, 2.0),  # saturated throughout: the oven settles well below the set point
    ],
)
def test_starved_heater_lets_the_crystal_drift(max_power_W, min_drop_K):
    cfg, _, out, last = run(oven={"max_power_W": max_power_W})
    oven = out["oven_C"][last]
    sat = out["heater_saturated"][last]
    assert sat.any()
    assert np.all(out["heater_W"][last] <= max_power_W)
    assert cfg.oven.setpoint_C - oven.min() > min_drop_K
    # The drift happens while saturated, and the coldest crystal is a saturated sample.
    assert sat[np.argmin(oven)]


def test_power_system_denying_the_heater_in_eclipse():
    cfg = parse(ThermalConfig, {}, "thermal")
    t = np.arange(0.0, 6 * PERIOD_S, DT_S)
    sun = square_orbit(t)
    available = np.where(sun > 0.0, np.inf, 0.0)  # heater off whenever the array is dark
    out = ThermalNetwork(cfg).simulate(t, sun, available_W=available)
    dark = sun == 0.0
    assert np.all(out["heater_W"][dark] == 0.0)
    # 35 min unheated with tau = C/G = 600 s: the oven falls most of the way to the bench.
    assert cfg.oven.setpoint_C - out["oven_C"][dark].min() > 5.0 * one_kelvin
    # ... and the anti-windup gets it back within 0.1 K before the next eclipse.
    sunlit_end = (np.mod(t, PERIOD_S) > PERIOD_S - ECLIPSE_S - 120.0) & ~dark
    late = sunlit_end & (t > PERIOD_S)
    assert np.max(np.abs(out["oven_C"][late] - cfg.oven.setpoint_C)) < tenth_of_a_kelvin
