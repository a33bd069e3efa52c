"""The oven heater: bounds (Hypothesis), anti-windup, and why the network solves it implicitly."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from mission.schema import parse
from mission.thermal import OvenConfig, OvenHeater, ThermalConfig, ThermalNetwork, heater_limit_W

tenth_of_a_kelvin = 0.1

temperatures_C = st.floats(-100.0, 150.0)
grants_W = st.one_of(st.none(), st.floats(-5.0, 20.0))


def sampled_command(heater: OvenHeater, temperature_C: float, dt_s: float, available_W: float | None = None) -> float:
    """A flight computer's sampled PI (zero-order hold) built from the heater's own law: read the oven now,
    hold the output for ``dt_s`` (the network solves the implicit form instead; the module docstring)."""
    return heater.settle(heater.setpoint_C - temperature_C, dt_s, heater_limit_W(heater.max_power_W, available_W))


@given(
    max_power_W=st.floats(0.01, 20.0),
    kp=st.floats(0.0, 100.0),
    ki=st.floats(1e-4, 10.0),
    steps=st.lists(st.tuples(temperatures_C, st.floats(0.1, 600.0), grants_W), min_size=1, max_size=50),
)
def test_sampled_command_stays_within_limits(max_power_W, kp, ki, steps):
    heater = OvenHeater(OvenConfig(max_power_W=max_power_W, proportional_gain_W_per_K=kp, integral_gain_W_per_K_s=ki))
    for temperature_C, dt_s, available_W in steps:
        p = sampled_command(heater, temperature_C, dt_s, available_W)
        assert 0.0 <= p <= max_power_W
        if available_W is not None:
            assert p <= max(0.0, available_W)
        assert 0.0 <= heater.integral_W <= max_power_W


@settings(max_examples=30, deadline=None)
@given(
    max_power_W=st.floats(0.05, 10.0),
    kp=st.floats(0.0, 50.0),
    ki=st.floats(1e-4, 1.0),
    sun=st.lists(st.floats(0.0, 1.0), min_size=2, max_size=200),
    grants=st.lists(st.floats(-1.0, 10.0), min_size=200, max_size=200),
    dt_s=st.floats(1.0, 600.0),
)
def test_network_heater_stays_within_limits(max_power_W, kp, ki, sun, grants, dt_s):
    cfg = parse(ThermalConfig, {"oven": {"max_power_W": max_power_W, "proportional_gain_W_per_K": kp, "integral_gain_W_per_K_s": ki}}, "thermal")
    t = dt_s * np.arange(len(sun))
    available = np.array(grants[: len(sun)])
    out = ThermalNetwork(cfg).simulate(t, np.array(sun), available_W=available)
    p = out["heater_W"][1:]
    assert np.all(p >= 0.0)
    assert np.all(p <= max_power_W)
    assert np.all(p <= np.maximum(available[1:], 0.0) + 1e-12)
    assert np.all(np.isfinite(out["oven_C"]))


def test_heater_limit():
    assert heater_limit_W(3.0) == 3.0
    assert heater_limit_W(3.0, 1.2) == 1.2
    assert heater_limit_W(3.0, -1.0) == 0.0
    assert heater_limit_W(3.0, math.inf) == 3.0


def test_anti_windup_freezes_the_integral_while_saturated():
    heater = OvenHeater(OvenConfig(max_power_W=1.0), integral_W=0.5)
    for _ in range(1000):  # a long cold spell, far below the set point
        assert sampled_command(heater, -20.0, 1.0) == 1.0
    assert heater.integral_W == 0.5
    # Back at the set point the command is the integral, not a wound-up 1000 s of error.
    assert sampled_command(heater, 28.0, 1.0) == 0.5


def _sampled_oven(dt_s, cfg=None, bench_C=14.0, span_s=3600.0):
    """The oven alone on a bench at fixed temperature, exact zero-order-hold plant, driven by
    the sampled controller; returns the last quarter of its temperatures."""
    cfg = OvenConfig() if cfg is None else cfg
    hold_W = cfg.conductance_to_bench_W_per_K * (cfg.setpoint_C - bench_C)
    heater = OvenHeater(cfg, integral_W=hold_W)
    a = math.exp(-dt_s * cfg.conductance_to_bench_W_per_K / cfg.heat_capacity_J_per_K)
    temp_C, temps = cfg.setpoint_C - 2.0, []
    for _ in range(int(span_s / dt_s)):
        p = sampled_command(heater, temp_C, dt_s)
        temp_C = a * temp_C + (1 - a) * (bench_C + p / cfg.conductance_to_bench_W_per_K)
        temps.append(temp_C)
    return np.array(temps[3 * len(temps) // 4 :])


def test_sampled_controller_is_stable_only_for_short_samples():
    # dt < 2 C / (G + Kp) = 29 s for the defaults (heater module docstring).
    fast = _sampled_oven(dt_s=2.0)
    assert np.max(np.abs(fast - 28.0)) < tenth_of_a_kelvin
    slow = _sampled_oven(dt_s=45.0)
    assert np.ptp(slow) > 1.0  # a limit cycle between the heater's limits
