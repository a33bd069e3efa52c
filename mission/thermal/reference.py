"""The thermal network's reference integrator: an L-stable Rosenbrock pair with error control.

Not flown: the mission steps the network with the backward Euler of
:class:`~mission.thermal.network.ThermalNetwork`. This module is the independent reference that
the tests (``tests/thermal/test_reference_integrator.py``) and ``benchmarks/engine_speed.py`` hold
that Euler against, beside scipy's LSODA.

Between events (eclipse edges, a heater that saturates, a change of the loads) the network
of :mod:`mission.thermal.network` is a smooth, stiff ODE: the closed oven loop relaxes in
~15 s, the structure in hours. :func:`integrate` advances any such system ``y' = f(t, y)``
over a long interval with the second-order, L-stable Rosenbrock method of MATLAB's ``ode23s``
and its third-order error estimate (L. F. Shampine and M. W. Reichelt, "The MATLAB ODE
Suite", SIAM J. Sci. Comput. 18, 1 (1997), sec. 3.1), which takes steps of minutes to hours
where the 30-s backward Euler of the engine takes one step per 30 s, and returns the state
at any requested times by the method's own continuous extension (same paper, eq. 3.2). It
never steps across a *breakpoint* (where the caller's loads jump): it stops there and
restarts, so a discontinuity costs one short step, not a failed one.

:func:`network_rhs` builds ``f`` and its Jacobian for the three-node network from *callables*
of time for the loads (``structure_W(t)``, ``bench_W(t)``, ``oven_W(t)``) and for the power
the heater may draw (``heater_limit_W(t)``), so that new loads (albedo by geometry, electrical
power dissipated in named nodes) plug in without touching the integrator. The state is
``(T_structure, T_bench, T_oven, I)`` [K, K, K, W], ``I`` the heater's integral term: the
continuous PI law ``P = clamp(Kp e + I, 0, limit)``, ``dI/dt = Ki e`` only while unsaturated
(conditional integration, Astrom & Murray, *Feedback Systems*, 2008, sec. 10.4), of which the
engine's implicit law is the backward-Euler discretisation.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from ..constants import STEFAN_BOLTZMANN_W_PER_M2_K4, ZERO_CELSIUS_K
from .config import ThermalConfig

__all__ = ["IntegrationStats", "integrate", "network_rhs", "heater_power_W", "heat_balance_W"]

_D = 1.0 / (2.0 + math.sqrt(2.0))  # ode23s: gamma = d
_E32 = 6.0 + math.sqrt(2.0)
_INSIDE_S = 1e-6  # how far inside an interval its end points are evaluated [s]


class IntegrationStats:
    """What :func:`integrate` did: accepted and rejected steps, right-hand-side evaluations."""

    def __init__(self) -> None:
        self.steps = 0
        self.rejected = 0
        self.evaluations = 0

    def __repr__(self) -> str:
        return f"IntegrationStats(steps={self.steps}, rejected={self.rejected}, evaluations={self.evaluations})"


def integrate(
    rhs: Callable[[float, np.ndarray], np.ndarray],
    jac: Callable[[float, np.ndarray], np.ndarray],
    t0: float,
    y0: ArrayLike,
    t_out: ArrayLike,
    breakpoints: ArrayLike = (),
    rtol: float = 1e-6,
    atol: ArrayLike = 1e-6,
    first_step_s: float = 1.0,
    max_step_s: float = math.inf,
    stats: IntegrationStats | None = None,
) -> np.ndarray:
    """Integrate ``y' = rhs(t, y)`` from ``(t0, y0)`` and return ``y`` at each of ``t_out``.

    Args:
        rhs: the right-hand side, smooth between breakpoints.
        jac: its Jacobian ``d rhs / d y`` (an approximation is enough: it only enters ``W``).
        t0: start time [s].
        y0: state at ``t0``.
        t_out: increasing output times, all ``>= t0`` [s].
        breakpoints: times where ``rhs`` may jump; no step crosses one [s].
        rtol, atol: per-step error tolerances (relative, absolute: a scalar or one per component).
        first_step_s: trial length of the first step [s]; after a breakpoint the last accepted length is tried.
        max_step_s: longest step [s].
        stats: filled with the step counts when given.

    Returns:
        ``(len(t_out), len(y0))`` array of states.

    Raises:
        ValueError: for output times before ``t0`` or not increasing.
    """
    times = np.asarray(t_out, dtype=float)
    y = np.array(y0, dtype=float)
    out = np.empty((times.size, y.size))
    if times.size == 0:
        return out
    if times[0] < t0 or np.any(np.diff(times) < 0):
        raise ValueError("integrate: t_out must be increasing and >= t0")
    st = stats if stats is not None else IntegrationStats()
    tol_abs = np.broadcast_to(np.asarray(atol, dtype=float), y.shape)
    t_end = float(times[-1])
    stops = sorted({float(b) for b in np.asarray(breakpoints, dtype=float).ravel().tolist() if t0 < b < t_end} | {t_end})
    eye = np.eye(y.size)
    t, j_out = float(t0), 0
    while j_out < times.size and times[j_out] <= t:  # outputs at the start
        out[j_out] = y
        j_out += 1
    h = first_step_s
    for stop in stops:
        h = min(h, max_step_s, stop - t)  # after a breakpoint: the last step size (error control trims it)
        # The loads may jump at both ends of the interval: evaluate just inside it there.
        f0 = rhs(t + min(_INSIDE_S, 0.01 * (stop - t)), y)
        st.evaluations += 1
        while t < stop:
            h = min(h, stop - t)
            if stop - t - h < 1e-9 * max(1.0, abs(stop)):
                h = stop - t  # land on the stop exactly
            y_new, k1, k2, f2, err = _rosenbrock_step(rhs, jac, t, y, f0, h, stop, eye)
            st.evaluations += 2
            scale = tol_abs + rtol * np.maximum(np.abs(y), np.abs(y_new))
            e = float(np.max(np.abs(err) / scale))
            if e <= 1.0:
                t_new = t + h
                if t_new >= stop:  # the next interval starts with its own loads
                    f2 = None
                j_out = _dense_output(out, times, j_out, t, t_new, y, k1, k2)
                t, y = t_new, y_new
                if f2 is not None:
                    f0 = f2
                st.steps += 1
            else:
                st.rejected += 1
            factor = 0.8 * (1.0 / max(e, 1e-10)) ** (1.0 / 3.0)
            h = min(max_step_s, h * min(5.0, max(0.2, factor)))
    while j_out < times.size:
        out[j_out] = y
        j_out += 1
    return out


def _rosenbrock_step(rhs, jac, t: float, y: np.ndarray, f0: np.ndarray, h: float, stop: float, eye: np.ndarray):
    """One ode23s step of ``h`` from ``(t, y)`` (``f0 = rhs(t, y)``): ``(y_new, k1, k2, f(t + h), error estimate)``.

    At the interval's end the right-hand side is evaluated just inside it (the loads may jump there).
    """
    w = eye - (h * _D) * jac(t, y)
    lu = np.linalg.inv(w)  # 4x4: an explicit inverse is cheaper than a factorisation object
    k1 = lu @ f0
    f1 = rhs(t + 0.5 * h, y + (0.5 * h) * k1)
    k2 = lu @ (f1 - k1) + k1
    y_new = y + h * k2
    f2: np.ndarray | None = rhs(t + h - (min(_INSIDE_S, 0.01 * h) if t + h >= stop else 0.0), y_new)
    k3 = lu @ (f2 - _E32 * (k2 - f1) - 2.0 * (k1 - f0))
    return y_new, k1, k2, f2, (h / 6.0) * (k1 - 2.0 * k2 + k3)


def _dense_output(out: np.ndarray, times: np.ndarray, j_out: int, t: float, t_new: float, y: np.ndarray, k1: np.ndarray, k2: np.ndarray) -> int:
    """Fill the outputs on ``(t, t_new]`` from the step's continuous extension; the next output's index.

    ``y(t + s h) = y + h [s (1 - s) k1 + s (s - 2d) k2] / (1 - 2d)`` (Shampine & Reichelt 1997, eq. 3.2).
    """
    h = t_new - t
    while j_out < times.size and times[j_out] <= t_new + 1e-12:
        s = (times[j_out] - t) / h
        out[j_out] = y + (h / (1.0 - 2.0 * _D)) * ((s * (1.0 - s)) * k1 + (s * (s - 2.0 * _D)) * k2)
        j_out += 1
    return j_out


def heater_power_W(cfg: ThermalConfig, oven_K: float, integral_W: float, limit_W: float) -> tuple[float, bool]:
    """The PI heater's power for an oven temperature and integral term: ``(P, saturated)`` [W]."""
    oven = cfg.oven
    e = oven.setpoint_C + ZERO_CELSIUS_K - oven_K
    p = oven.proportional_gain_W_per_K * e + integral_W
    if p >= limit_W:
        return limit_W, True
    if p <= 0.0:
        return 0.0, True
    return p, False


def network_rhs(
    cfg: ThermalConfig,
    structure_W: Callable[[float], float],
    bench_W: Callable[[float], float],
    heater_limit_W: Callable[[float], float],
    oven_W: Callable[[float], float] | None = None,
):
    """The three-node network with its PI heater as ``(rhs, jac)`` for :func:`integrate`.

    Args:
        cfg: the thermal section (capacities, conductances, radiator, heater gains).
        structure_W: heat absorbed and dissipated in the structure at time t [W].
        bench_W: heat dissipated in the bench at time t [W].
        heater_limit_W: most the heater may draw at time t [W] (its rating, or less when the
            power system sheds it).
        oven_W: other heat in the oven at time t [W] (none by default).

    Returns:
        ``(rhs, jac)`` over the state ``(T_s, T_b, T_o, I)`` [K, K, K, W].
    """
    st, be, ov = cfg.structure, cfg.bench, cfg.oven
    c_s, c_b, c_o = st.heat_capacity_J_per_K, be.heat_capacity_J_per_K, ov.heat_capacity_J_per_K
    g_sb, g_bo = be.conductance_to_structure_W_per_K, ov.conductance_to_bench_W_per_K
    esa = st.emissivity * STEFAN_BOLTZMANN_W_PER_M2_K4 * st.area_m2
    space4 = cfg.environment.deep_space_K**4
    kp, ki = ov.proportional_gain_W_per_K, ov.integral_gain_W_per_K_s
    set_K = ov.setpoint_C + ZERO_CELSIUS_K
    max_W = ov.max_power_W
    q_oven = oven_W if oven_W is not None else (lambda t: 0.0)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        ts, tb, to, integral = y
        e = set_K - to
        limit = min(max_W, max(0.0, heater_limit_W(t)))
        p = kp * e + integral
        if p >= limit:
            p, d_int = limit, 0.0
        elif p <= 0.0:
            p, d_int = 0.0, 0.0
        else:
            d_int = ki * e
        if (integral >= max_W and d_int > 0.0) or (integral <= 0.0 and d_int < 0.0):
            d_int = 0.0  # the integral stays within [0, max_power_W], as the engine's
        return np.array(
            [
                (structure_W(t) - esa * (ts**4 - space4) + g_sb * (tb - ts)) / c_s,
                (bench_W(t) + g_sb * (ts - tb) + g_bo * (to - tb)) / c_b,
                (p + q_oven(t) + g_bo * (tb - to)) / c_o,
                d_int,
            ]
        )

    def jac(t: float, y: np.ndarray) -> np.ndarray:
        ts, tb, to, integral = y
        limit = min(max_W, max(0.0, heater_limit_W(t)))
        p = kp * (set_K - to) + integral
        free = 0.0 < p < limit
        return np.array(
            [
                [(-4.0 * esa * ts**3 - g_sb) / c_s, g_sb / c_s, 0.0, 0.0],
                [g_sb / c_b, -(g_sb + g_bo) / c_b, g_bo / c_b, 0.0],
                [0.0, g_bo / c_o, (-(kp if free else 0.0) - g_bo) / c_o, (1.0 / c_o) if free else 0.0],
                [0.0, 0.0, -ki if free else 0.0, 0.0],
            ]
        )

    return rhs, jac


def heat_balance_W(cfg: ThermalConfig, temperatures_K, absorbed_W: float, structure_W: float, bench_W: float, heater_W: float) -> np.ndarray:
    """Net heat flow into each node, ``C_i dT_i/dt`` [W]: the network's balance written out, against which the tests
    hold the engine's steady state (not flown: the engine's backward Euler, :mod:`mission.thermal.network`, has its own).

    Args:
        cfg: the thermal section.
        temperatures_K: (structure, bench, oven) temperatures [K].
        absorbed_W: environment load absorbed by the structure [W].
        structure_W, bench_W: electrical dissipation in the structure and on the bench [W].
        heater_W: the oven heater's power [W].

    Returns:
        ``[Q_structure, Q_bench, Q_oven]`` [W]; divide by the heat capacities for dT/dt.
    """
    ts, tb, to = (float(v) for v in temperatures_K)
    st = cfg.structure
    g_sb = cfg.bench.conductance_to_structure_W_per_K
    g_bo = cfg.oven.conductance_to_bench_W_per_K
    esa = st.emissivity * STEFAN_BOLTZMANN_W_PER_M2_K4 * st.area_m2
    rad = esa * (ts**4 - cfg.environment.deep_space_K**4)
    return np.array([absorbed_W + structure_W - rad + g_sb * (tb - ts), bench_W + g_sb * (ts - tb) + g_bo * (to - tb), heater_W + g_bo * (tb - to)])
