"""Electrical heat in the network: a window's self-heating of the bench against the hand
calculation, the node ledger, and the heat balance the long-interval integrators use."""

import math

import numpy as np
import pytest

from mission.schema import parse
from mission.thermal import (
    ThermalConfig,
    ThermalNetwork,
    fibre_offset_um,
)
from mission.thermal.reference import heat_balance_W

tenth_of_a_kelvin = 0.1
one_milliwatt = 1e-3
ZERO_C_K = 273.15


def test_a_window_warms_the_bench_as_the_hand_calculation_says():
    # 10 W of stage drivers on the bench for 30 min. By hand: the bench (C = 4000 J/K) leaks
    # through G = G_sb + G_ob = 0.5 + 0.05 W/K to the structure (18 kJ/K, nearly still) and the
    # oven (held at its set point), so dT = P/G (1 - exp(-t G/C)) = 18.18 K x 0.219 = 3.99 K
    # (the "~4 K"; 4.5 K if adiabatic).
    cfg = parse(ThermalConfig, {}, "thermal")
    t = np.arange(0.0, 1800.0 + 1, 30.0)
    absorbed_W = 300.0  # any constant load: the test compares two runs that differ by the window
    quiet = ThermalNetwork(cfg).simulate(t, absorbed_W=absorbed_W, structure_W=62.0, bench_W=3.0)
    window = ThermalNetwork(cfg).simulate(t, absorbed_W=absorbed_W, structure_W=62.0, bench_W=13.0)
    b = cfg.bench
    g_W_per_K = b.conductance_to_structure_W_per_K + cfg.oven.conductance_to_bench_W_per_K
    hand_K = 10.0 / g_W_per_K * (1.0 - math.exp(-1800.0 * g_W_per_K / b.heat_capacity_J_per_K))
    rise_K = window["bench_C"][-1] - quiet["bench_C"][-1]
    assert rise_K == pytest.approx(hand_K, abs=tenth_of_a_kelvin)
    # Through the bench's expansion the fibre's optimum moves 0.4 um/K x 4 K = 1.6 um laterally and
    # 4.8 um axially: a fifth of the 7 um lateral (90 %) tolerance from one window.
    dx, _, dz = fibre_offset_um(window["bench_C"][-1], quiet["bench_C"][-1], b.expansion_um_per_K)
    assert dx == pytest.approx(1.6, abs=0.05) and dz == pytest.approx(4.8, abs=0.15)


def test_step_books_the_electrical_heat_of_each_node():
    cfg = parse(ThermalConfig, {}, "thermal")
    net = ThermalNetwork(cfg)
    heater_J = 0.0
    for k in range(200):
        net.step(30.0, absorbed_W=250.0 + 50.0 * math.sin(k / 10), structure_W=62.0 + k % 3, bench_W=3.0 + 10.0 * (k > 100))
        heater_J += net.heater_W * 30.0
    assert net.dissipated_J["structure"] == pytest.approx(30.0 * sum(62.0 + k % 3 for k in range(200)), rel=1e-12)
    assert net.dissipated_J["bench"] == pytest.approx(30.0 * (3.0 * 200 + 10.0 * 99), rel=1e-12)
    assert net.dissipated_J["oven"] == pytest.approx(heater_J, rel=1e-12)


def test_heat_balance_vanishes_at_the_network_steady_state():
    # Backward Euler's fixed point is the exact steady state (the radiation linearisation is
    # exact at T' = T), so the heat balance of the long-interval integrators must be zero there.
    cfg = parse(ThermalConfig, {}, "thermal")
    net = ThermalNetwork(cfg)
    t = np.arange(0.0, 40 * 86400.0, 600.0)
    out = net.simulate(t, absorbed_W=280.0, structure_W=62.0, bench_W=5.0)
    temps_K = np.array([out["structure_C"][-1], out["bench_C"][-1], out["oven_C"][-1]]) + ZERO_C_K
    q = heat_balance_W(cfg, temps_K, 280.0, 62.0, 5.0, float(out["heater_W"][-1]))
    assert np.max(np.abs(q)) < one_milliwatt
    # Away from it the balance drives the temperatures back: a warmer bench loses heat.
    hot = heat_balance_W(cfg, temps_K + [0.0, 1.0, 0.0], 280.0, 62.0, 5.0, float(out["heater_W"][-1]))
    assert hot[1] == pytest.approx(-(cfg.bench.conductance_to_structure_W_per_K + cfg.oven.conductance_to_bench_W_per_K), rel=1e-9)


def test_simulate_books_the_same_heat_as_steps():
    cfg = parse(ThermalConfig, {}, "thermal")
    t = np.arange(0.0, 3000.0 + 1, 30.0)
    bench_W = 3.0 + 10.0 * (t > 1200)
    batch = ThermalNetwork(cfg)
    batch.simulate(t, absorbed_W=280.0, structure_W=62.0, bench_W=bench_W)
    single = ThermalNetwork(cfg)
    for k in range(1, len(t)):
        single.step(30.0, absorbed_W=280.0, structure_W=62.0, bench_W=float(bench_W[k]))
    for node in ("structure", "bench", "oven"):
        assert batch.dissipated_J[node] == pytest.approx(single.dissipated_J[node], rel=1e-12)
