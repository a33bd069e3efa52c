"""The long-interval thermal integrator against closed forms, scipy's LSODA and the 30-s Euler.

References: the analytic solution of a linear RC chain with constant loads (the exponential
of its matrix), scipy's LSODA at rtol 1e-10 on the same right-hand side, and the engine's
30-s backward Euler (:class:`mission.thermal.network.ThermalNetwork`), whose own first-order
error bounds how closely anything exact can agree with it.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from mission.constants import ZERO_CELSIUS_K as K0
from mission.engine import orbit_for
from mission.scenario import load_scenario
from mission.thermal.loads import sun_tracking_terms_W
from mission.thermal.network import ThermalNetwork
from mission.thermal.reference import IntegrationStats, integrate, network_rhs


def test_linear_chain_matches_the_matrix_exponential():
    # Two nodes, C = (1000, 10) J/K, G = 5 W/K between them, 0.5 W/K to a 0-K sink, 20 W in:
    # stiff (time constants 2 s and ~2000 s). Exact: y(t) = y_eq + expm(A t) (y0 - y_eq).
    a = np.array([[-(5.0 + 0.5) / 1000, 5.0 / 1000], [5.0 / 10, -5.0 / 10]])
    b = np.array([20.0 / 1000, 0.0])
    y_eq = np.linalg.solve(a, -b)
    y0 = np.array([250.0, 300.0])
    t = np.linspace(0.0, 20_000.0, 41)
    exact = np.array([y_eq + expm(a * ti) @ (y0 - y_eq) for ti in t])
    stats = IntegrationStats()
    got = integrate(lambda _t, y: a @ y + b, lambda _t, y: a, 0.0, y0, t, rtol=1e-6, atol=1e-6, stats=stats)
    assert np.max(np.abs(got - exact)) < 5e-3  # K over 250 steps of local tolerance 1e-6 (relative to ~300 K)
    assert stats.steps < 300  # long steps through the stiff mode (an explicit method needs h < 4 s: 5000 steps)


def test_breakpoints_are_not_crossed():
    # A load that switches on at t = 100 s: y' = H(t - 100). Exact: max(0, t - 100).
    t = np.array([50.0, 100.0, 150.0, 300.0])
    got = integrate(
        lambda s, y: np.array([1.0 if s >= 100.0 else 0.0]), lambda s, y: np.zeros((1, 1)), 0.0, [0.0], t, breakpoints=[100.0], rtol=1e-10, atol=1e-10
    )
    assert got[:, 0] == pytest.approx([0.0, 0.0, 50.0, 200.0], abs=1e-9)


def test_output_times_before_the_start_are_refused():
    with pytest.raises(ValueError, match="t_out must be increasing"):
        integrate(lambda t, y: -y, lambda t, y: -np.eye(1), 10.0, [1.0], [5.0])


def _cases():
    seen, out = set(), []
    for path in sorted(Path("scenarios").glob("*.yaml")):
        sc = load_scenario(path)
        key = (sc.orbit, sc.stations, sc.thermal, sc.mission.step_s)
        if key not in seen:  # scenarios that share orbit and thermal share the answer
            seen.add(key)
            out.append(path.stem)
    return out


@pytest.mark.parametrize("name", _cases())
def test_a_day_of_every_scenario_against_lsoda_and_the_30s_euler(name):
    """The engine's loads (each orbit sample held over its step), one day, heater free."""
    sc = load_scenario(f"scenarios/{name}.yaml")
    orbit = orbit_for(sc, 15)
    cfg, dt = sc.thermal, sc.mission.step_s
    sun = orbit.sunlit_fraction
    n = len(sun) - 1
    per_sun, always = sun_tracking_terms_W(cfg)
    always += cfg.structure.dissipation_W  # the network's default structure heat in its sunlit-fraction mode
    euler = ThermalNetwork(cfg)
    y0 = [euler.state.structure_C + K0, euler.state.bench_C + K0, euler.state.oven_C + K0, euler.heater.integral_W]
    rows = [[euler.state.structure_C, euler.state.bench_C, euler.state.oven_C]]
    for k in range(n):
        s = euler.step(dt, float(sun[k]))
        rows.append([s.structure_C, s.bench_C, s.oven_C])
    ref = np.array(rows)

    def sun_at(t):
        return float(sun[min(int(math.floor(t / dt)), n)])

    rhs, jac = network_rhs(cfg, lambda t: per_sun * sun_at(t) + always, lambda t: cfg.bench.dissipation_W, lambda t: cfg.oven.max_power_W)
    breaks = (np.nonzero(np.diff(sun[:n]) != 0)[0] + 1) * dt
    grid = np.arange(n + 1) * dt
    fast = integrate(rhs, jac, 0.0, y0, grid, breaks, rtol=1e-6, atol=1e-4)[:, :3] - K0
    # LSODA, interval by interval between the load changes.
    edges = [0.0, *breaks.tolist(), grid[-1]]
    y, path = np.array(y0), [np.array(y0)]
    for a, b in zip(edges[:-1], edges[1:]):
        mid = 0.5 * (a + b)
        sol = solve_ivp(lambda t, yy: rhs(mid, yy), (a, b), y, method="LSODA", rtol=1e-10, atol=1e-8, t_eval=grid[(grid > a) & (grid <= b)])
        path.extend(sol.y.T)
        y = sol.y[:, -1]
    lsoda = np.array(path)[:, :3] - K0
    assert np.max(np.abs(fast - lsoda)) < 0.005  # K: the integrator's own error
    # Against the 30-s Euler: within the 0.05 K of the issue on the bench and, once the oven's
    # start-up transient (its closed loop is 15 s, half a step) is over, the oven. The structure
    # differs by up to ~0.06 K, which is the Euler's error, not this integrator's: LSODA shows it.
    settled = grid > 600.0
    assert np.max(np.abs(fast[:, 1] - ref[:, 1])) < 0.05
    assert np.max(np.abs(fast[settled, 2] - ref[settled, 2])) < 0.05
    euler_err = np.max(np.abs(ref[:, 0] - lsoda[:, 0]))
    assert np.max(np.abs(fast[:, 0] - ref[:, 0])) < euler_err + 0.005
