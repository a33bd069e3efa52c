"""The thermal network against analytic solutions: energy balance, radiative equilibrium,
the two-node RC exponential, stability with a tiny oven, and the bench's expansion."""

import math

import numpy as np
import pytest

from mission.constants import STEFAN_BOLTZMANN_W_PER_M2_K4
from mission.schema import parse
from mission.thermal import (
    ThermalConfig,
    ThermalNetwork,
    ThermalState,
    fibre_offset_um,
)
from mission.thermal.loads import sun_tracking_terms_W

one_kelvin = 1.0
tenth_of_a_kelvin = 0.1
ten_millikelvin = 0.01
ZERO_C_K = 273.15


def config(**sections) -> ThermalConfig:
    return parse(ThermalConfig, sections, "thermal")


def square_orbit(t_s, period_s=94.5 * 60, eclipse_s=35 * 60, ramp_s=8.0):
    """Sunlit fraction of a circular orbit: sunlit, then eclipse, with linear penumbra ramps."""
    phase = np.mod(t_s, period_s)
    sunlit_end = period_s - eclipse_s
    entering = np.clip((sunlit_end - phase) / ramp_s + 0.5, 0.0, 1.0)
    leaving = np.clip(phase / ramp_s + 0.5, 0.0, 1.0)
    return entering * leaving


def test_energy_balance_closes_over_orbits():
    # Start far from equilibrium so that the stored energy is a large part of the budget.
    cfg = config(initial={"structure_C": -40.0, "bench_C": -10.0, "oven_C": 5.0})
    net = ThermalNetwork(cfg)
    t = np.arange(0.0, 3 * 94.5 * 60, 30.0)
    out = net.simulate(t, square_orbit(t))
    caps = {"structure": cfg.structure.heat_capacity_J_per_K, "bench": cfg.bench.heat_capacity_J_per_K, "oven": cfg.oven.heat_capacity_J_per_K}
    stored_J = sum(c * (out[f"{k}_C"][-1] - out[f"{k}_C"][0]) for k, c in caps.items())
    dt = np.diff(t)
    heat_in_J = float(np.sum(out["heat_in_W"][1:] * dt))
    radiated_J = float(np.sum(out["radiated_W"][1:] * dt))
    # The integrator's own fluxes: the discrete balance holds to rounding.
    assert stored_J == pytest.approx(heat_in_J - radiated_J, rel=1e-9)
    assert abs(stored_J) > 0.05 * heat_in_J  # the test is not trivially periodic
    # Against the exact Stefan-Boltzmann law on the trajectory (trapezoid rule): backward
    # Euler's first-order error, relative to the ~6 MJ that flowed through the network.
    st = cfg.structure
    ts_K = out["structure_C"] + ZERO_C_K
    exact_W = st.emissivity * STEFAN_BOLTZMANN_W_PER_M2_K4 * st.area_m2 * (ts_K**4 - cfg.environment.deep_space_K**4)
    exact_radiated_J = float(np.sum(0.5 * (exact_W[1:] + exact_W[:-1]) * dt))
    assert stored_J == pytest.approx(heat_in_J - exact_radiated_J, abs=1e-3 * heat_in_J)


@pytest.mark.parametrize(
    "sunlit, golden_C",
    [
        # T = (Q / (eps sigma A))^(1/4) with the default loads and F = 0.86, on the default box
        # (0.8-m cube, a third of each face bare, 0.2112 m^2 a face): A_sun = 4 x 0.2112 / pi
        # = 0.26891 m^2, A_earth = 0.2112 + 4 x 0.2112 x F_side/F_nadir (0.26729/0.85976 at 500 km)
        # = 0.47384 m^2. Q = 403.445 W in sunlight (0.5*1361*A_sun + 0.5*1361*0.30*0.86*A_earth
        # + 0.8*237*0.86*A_earth + 60 W), 137.262 W in eclipse; eps sigma A = 0.8 * 5.670374419e-8 * 1.2672.
        (1.0, 16.29060468099766),
        (0.0, -52.0946982907864),
    ],
)
def test_single_node_radiative_equilibrium(sunlit, golden_C):
    cfg = config(bench={"conductance_to_structure_W_per_K": 0.0}, environment={"earth_view_factor": 0.86})
    st = cfg.structure
    per_sun_W, always_W = sun_tracking_terms_W(cfg)
    q_W = per_sun_W * sunlit + always_W + st.dissipation_W  # the sun-tracking loads and the platform's dissipation
    eps_sigma_A = st.emissivity * STEFAN_BOLTZMANN_W_PER_M2_K4 * st.area_m2
    analytic_C = (q_W / eps_sigma_A) ** 0.25 - ZERO_C_K
    assert analytic_C == pytest.approx(golden_C, abs=1e-9)
    net = ThermalNetwork(cfg)
    # ~50 structure time constants (tau = C / (4 eps sigma A T^3) ~ 0.6-2 h).
    t = np.arange(0.0, 4 * 86400.0, 300.0)
    out = net.simulate(t, np.full(t.shape, sunlit))
    assert out["structure_C"][-1] == pytest.approx(analytic_C, abs=tenth_of_a_kelvin)


def _two_node(dt_s, span_s=3000.0):
    """Bench and oven alone (no path to the structure), heater off, oven 20 K above bench."""
    cfg = config(bench={"conductance_to_structure_W_per_K": 0.0, "dissipation_W": 0.0})
    net = ThermalNetwork(cfg, ThermalState(structure_C=0.0, bench_C=20.0, oven_C=40.0))
    t = np.arange(0.0, span_s + dt_s / 2, dt_s)
    out = net.simulate(t, np.zeros(t.shape), heater_W=0.0)
    c_b, c_o = cfg.bench.heat_capacity_J_per_K, cfg.oven.heat_capacity_J_per_K
    g = cfg.oven.conductance_to_bench_W_per_K
    # Two capacitors through one conductance: the difference decays with the reduced
    # capacity, tau = C_b C_o / (G (C_b + C_o)) = 573.4 s (C_b = 4.5 kg x 896, C_o = 0.075 kg
    # x 385 J/(kg K)); the mean is conserved.
    tau_s = c_b * c_o / (g * (c_b + c_o))
    mean_C = (c_b * 20.0 + c_o * 40.0) / (c_b + c_o)
    diff_K = 20.0 * np.exp(-t / tau_s)
    oven_C = mean_C + c_b / (c_b + c_o) * diff_K
    bench_C = mean_C - c_o / (c_b + c_o) * diff_K
    return out, oven_C, bench_C, tau_s


def test_two_node_step_response_matches_exponential():
    out, oven_C, bench_C, tau_s = _two_node(dt_s=1.0)
    assert tau_s == pytest.approx(573.3937, abs=1e-3)
    # Backward Euler's error peaks near dT0 * dt / (2 e tau) = 6 mK here.
    assert np.max(np.abs(out["oven_C"] - oven_C)) < ten_millikelvin
    assert np.max(np.abs(out["bench_C"] - bench_C)) < ten_millikelvin
    assert np.all(out["heater_W"][1:] == 0.0)  # sample 0 is the state before the first step


def test_two_node_step_response_at_the_mission_step():
    out, oven_C, _, _ = _two_node(dt_s=30.0)
    # First-order error at dt = 30 s: ~ 20 K * 30 / (2 e 573 s) = 0.19 K at worst.
    assert np.max(np.abs(out["oven_C"] - oven_C)) < 0.25 * one_kelvin


def test_tiny_oven_with_stiff_controller_is_stable():
    # A 1-J/K oven with a 100-W/K controller at 10-min steps: an explicit step would blow up
    # (dt (G + Kp) / C ~ 6e4); the implicit one must hold the set point.
    cfg = config(oven={"mass_kg": 1.0 / 385.0, "proportional_gain_W_per_K": 100.0, "integral_gain_W_per_K_s": 10.0})
    net = ThermalNetwork(cfg)
    t = np.arange(0.0, 10 * 94.5 * 60, 600.0)
    out = net.simulate(t, square_orbit(t))
    assert np.all(np.isfinite(out["oven_C"]))
    assert np.max(np.abs(out["oven_C"][5:] - cfg.oven.setpoint_C)) < tenth_of_a_kelvin
    assert np.all((out["heater_W"] >= 0) & (out["heater_W"] <= cfg.oven.max_power_W))


def test_step_and_simulate_agree():
    cfg = config()
    t = np.arange(0.0, 3600.0, 30.0)
    sun = square_orbit(t)
    batch = ThermalNetwork(cfg).simulate(t, sun)
    single = ThermalNetwork(cfg)
    for f in sun[1:]:
        state = single.step(30.0, float(f))
    assert state.oven_C == batch["oven_C"][-1]
    assert state.structure_C == batch["structure_C"][-1]
    assert single.heater_W == batch["heater_W"][-1]


def test_simulate_in_chunks_equals_one_run():
    cfg = config()
    t = np.arange(0.0, 2 * 94.5 * 60, 30.0)
    sun = square_orbit(t)
    whole = ThermalNetwork(cfg).simulate(t, sun)
    net = ThermalNetwork(cfg)
    net.simulate(t[:100], sun[:100])
    second = net.simulate(t[99:], sun[99:])
    np.testing.assert_array_equal(second["bench_C"], whole["bench_C"][99:])
    np.testing.assert_array_equal(second["heater_W"], whole["heater_W"][99:])


def test_bad_inputs_to_the_integrator():
    net = ThermalNetwork(config())
    with pytest.raises(ValueError, match="sunlit_fraction must be in"):
        net.step(30.0, 1.5)
    with pytest.raises(ValueError, match="dt_s must be > 0"):
        net.step(0.0, 1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        net.simulate([0.0, 30.0, 30.0], [1.0, 1.0, 1.0])


def test_fibre_offset_is_linear_expansion():
    # 5 K above the reference with (0.4, 0.4, 1.2) um/K: (2, 2, 6) um.
    dx, dy, dz = fibre_offset_um(25.0, 20.0, (0.4, 0.4, 1.2))
    assert (dx, dy, dz) == pytest.approx((2.0, 2.0, 6.0), abs=1e-12)
    assert isinstance(dx, float)
    arr = fibre_offset_um(np.array([18.0, 20.0, 22.0]), 20.0, (0.4, -0.1, 1.2))
    np.testing.assert_allclose(arr[1], [0.2, 0.0, -0.2], atol=1e-12)
    assert math.isclose(arr[2][0], -2.4)
