"""The lumped thermal network of the satellite: structure -> optical bench -> crystal oven.

Each node i obeys the lumped-parameter (nodal) heat balance of spacecraft thermal analysis
(Gilmore, *Spacecraft Thermal Control Handbook* vol. 1, 2nd ed., 2002)

    C_i dT_i/dt = Q_i(t) + sum_j G_ij (T_j - T_i) - eps_i sigma A_i (T_i^4 - T_space^4).

Only the structure sees space. Its load is the absorbed sunlight, albedo and Earth IR
(:class:`~mission.thermal.loads.EnvironmentLoads`, by orbit geometry; or, for a bare sunlit
fraction, the sun-tracking approximation of :func:`~mission.thermal.loads.sun_tracking_terms_W`)
plus the electrical dissipation inside the body. The bench carries the heat of the pump
laser, detectors and, while aligning, the stage drivers; the oven carries the heater. The
electrical dissipation of each node is an explicit input (``structure_W``, ``bench_W``), so
a mission can close its energy ledger: every watt the power system delivers is heat in a
named node. The bench and the oven are wrapped (MLI) and see only their mounts, so their
radiative exchange is folded into the conductances.

Integrator: linearly implicit (Rosenbrock-)Euler. The radiation term is linearised about the
start of the step, ``T'^4 ~ T^4 + 4 T^3 (T' - T)``, conduction and the PI heater law are
taken at the end of the step, and the resulting tridiagonal 3x3 system is solved in closed
form. Backward Euler is A-stable, so the 30-J/K oven (time constant C/G = 600 s, and ~15 s
with its controller closed) and the 18-kJ/K structure share one 30-s step without
sub-cycling; an explicit RK4 would need dt < ~40 s for the closed oven loop and gains the
scenario may raise. Its error is first order, ~dt/(2 tau) of a transient: ~2.5 % of a
10-min transient at dt = 30 s, well inside the uncertainty of the lumped parameters. The
heat radiated in a step is the linearised value actually used, so the discrete energy
balance closes to rounding.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from ..constants import STEFAN_BOLTZMANN_W_PER_M2_K4, ZERO_CELSIUS_K
from .config import ThermalConfig
from .heater import OvenHeater, heater_limit_W
from .loads import sun_tracking_terms_W

__all__ = ["NODES", "ThermalState", "ThermalNetwork", "fibre_offset_um"]

#: Node names, in the order of the chain (structure -- bench -- oven).
NODES = ("structure", "bench", "oven")


@dataclasses.dataclass(frozen=True)
class ThermalState:
    """Temperatures of the three nodes [degC]."""

    structure_C: float
    bench_C: float
    oven_C: float


def fibre_offset_um(bench_temperature_C, reference_C: float, expansion_um_per_K: Sequence[float]):
    """Displacement of the input fibre's tip by the bench's thermal expansion [um].

    Linear expansion, ``d_k = k_k (T_bench - T_ref)`` per axis, with ``k_k`` the CTE of the
    mount times its lever arm (e.g. 23.6e-6 /K aluminium x 17 mm = 0.40 um/K).

    Args:
        bench_temperature_C: bench temperature, scalar or array [degC].
        reference_C: bench temperature at which the offset is zero [degC].
        expansion_um_per_K: (x, y, z) coefficients [um/K].

    Returns:
        ``(dx, dy, dz)`` in um: floats for a scalar temperature, arrays for an array.
    """
    kx, ky, kz = expansion_um_per_K
    if isinstance(bench_temperature_C, float):  # the engine's scalar fast path: no numpy per step
        d = bench_temperature_C - reference_C
        return kx * d, ky * d, kz * d
    delta_K = np.asarray(bench_temperature_C, dtype=float) - reference_C
    if delta_K.ndim == 0:
        d = float(delta_K)
        return kx * d, ky * d, kz * d
    return kx * delta_K, ky * delta_K, kz * delta_K


class ThermalNetwork:
    """Three-node lumped RC network with radiation to space and the oven's PI heater.

    Args:
        cfg: the thermal section.
        state: initial temperatures; ``cfg.initial`` when omitted.

    Attributes:
        state: the current :class:`ThermalState`.
        heater: the oven's :class:`~mission.thermal.heater.OvenHeater` (its integral term is
            the controller's memory between steps).
        heater_W: heater power over the last step [W].
        heater_saturated: whether the last step's heater command hit a limit.
        dissipated_J: electrical heat deposited by :meth:`step` and :meth:`simulate` so far, per node
            (``structure``, ``bench``, ``oven``: the heater) [J]; the absorbed environment
            load is not in it.
    """

    def __init__(self, cfg: ThermalConfig, state: ThermalState | None = None):
        self.cfg = cfg
        if state is None:
            ini = cfg.initial
            state = ThermalState(ini.structure_C, ini.bench_C, ini.oven_C)
        self.state = state
        oven = cfg.oven
        # Bumpless start: preload the integral with the power that holds the oven at its set
        # point against the leak to the bench as it is now.
        hold_W = oven.conductance_to_bench_W_per_K * (oven.setpoint_C - state.bench_C)
        self.heater = OvenHeater(oven, integral_W=hold_W)
        self.heater_W = self.heater.integral_W
        self.heater_saturated = False
        self.dissipated_J = {"structure": 0.0, "bench": 0.0, "oven": 0.0}
        self._per_sun_W, self._always_W = sun_tracking_terms_W(cfg)

    def step(
        self,
        dt_s: float,
        sunlit_fraction: float | None = None,
        heater_W: float | None = None,
        available_W: float | None = None,
        *,
        absorbed_W: float | None = None,
        structure_W: float | None = None,
        bench_W: float | None = None,
    ) -> ThermalState:
        """Advance the network by one step (backward Euler: the inputs hold over the step).

        Args:
            dt_s: step length [s] (> 0; any length is stable).
            sunlit_fraction: sunlit fraction over the step, in [0, 1], for the sun-tracking
                load approximation; give either this or ``absorbed_W``.
            heater_W: a fixed heater power for the step [W] (clipped to the heater's limits);
                ``None`` lets the PI controller decide.
            available_W: power the power system grants the heater [W]; ``None`` for no cap.
            absorbed_W: environment load on the structure over the step [W]
                (:meth:`~mission.thermal.loads.EnvironmentLoads.absorbed_W`).
            structure_W: electrical dissipation in the structure [W];
                ``cfg.structure.dissipation_W`` when omitted.
            bench_W: electrical dissipation on the bench [W]; ``cfg.bench.dissipation_W`` when omitted.

        Returns:
            The new :class:`ThermalState` (also stored in ``self.state``).
        """
        if not dt_s > 0:
            raise ValueError(f"step: dt_s must be > 0, got {dt_s!r}")
        env_W = self._environment_W(sunlit_fraction, absorbed_W, "step")
        q_s, q_b = self._dissipation_W(structure_W, bench_W)
        self._run([float(dt_s)], [float(env_W) + q_s], [q_b], [available_W], heater_W)
        led = self.dissipated_J
        led["structure"] += q_s * dt_s
        led["bench"] += q_b * dt_s
        led["oven"] += self.heater_W * dt_s
        return self.state

    def _environment_W(self, sunlit_fraction, absorbed_W, where: str):
        if (sunlit_fraction is None) == (absorbed_W is None):
            raise ValueError(f"{where}: give exactly one of sunlit_fraction and absorbed_W")
        if absorbed_W is not None:
            return absorbed_W
        sun = np.asarray(sunlit_fraction, dtype=float)
        if not (np.all(sun >= 0.0) and np.all(sun <= 1.0)):
            raise ValueError(f"{where}: sunlit_fraction must be in [0, 1], got {sunlit_fraction!r}")
        return self._per_sun_W * sun + self._always_W

    def _dissipation_W(self, structure_W, bench_W):
        return (self.cfg.structure.dissipation_W if structure_W is None else structure_W, self.cfg.bench.dissipation_W if bench_W is None else bench_W)

    def simulate(
        self, t_s, sunlit_fraction=None, available_W=None, heater_W: float | None = None, *, absorbed_W=None, structure_W=None, bench_W=None
    ) -> dict[str, np.ndarray]:
        """Run the network over a time grid, with the heater controller inside.

        Starts from (and leaves the network at) the current state, so a long run can be fed
        in chunks. Sample 0 is the state at ``t_s[0]``; sample i > 0 the state at ``t_s[i]``
        after a step over ``(t_s[i-1], t_s[i]]`` that uses ``sunlit_fraction[i]`` (or
        ``absorbed_W[i]``), the dissipations and ``available_W[i]`` at ``i`` (the end-of-step
        values, as backward Euler does).

        Args:
            t_s: strictly increasing times [s].
            sunlit_fraction: sunlit fraction at each time, in [0, 1] (sun-tracking loads).
            available_W: heater power granted at each time [W], a scalar, or ``None``.
            heater_W: a fixed heater power for every step [W]; ``None`` for the controller.
            absorbed_W: environment load on the structure at each time [W], instead of
                ``sunlit_fraction``.
            structure_W, bench_W: electrical dissipation at each time (or scalars) [W];
                the config's ``dissipation_W`` when omitted.

        Returns:
            Arrays of ``len(t_s)``: ``t_s``; ``structure_C``, ``bench_C``, ``oven_C`` [degC];
            and, per step (sample 0 holds the values at the initial state), ``heater_W``,
            ``heater_saturated`` (bool), ``heat_in_W`` (absorbed + dissipated + heater) and
            ``radiated_W`` (to space, the value the integrator used) [W].
        """
        t = np.asarray(t_s, dtype=float)
        n = t.size
        if n and np.any(np.diff(t) <= 0):
            raise ValueError("simulate: t_s must be strictly increasing")
        env = np.broadcast_to(np.asarray(self._environment_W(sunlit_fraction, absorbed_W, "simulate"), dtype=float), t.shape)
        d_s, q_b = (np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in self._dissipation_W(structure_W, bench_W))
        q_s = env + d_s
        if available_W is None:
            caps = [None] * (n - 1 if n else 0)
        else:
            caps = np.broadcast_to(np.asarray(available_W, dtype=float), t.shape)[1:].tolist()
        s0 = self.state
        ts0 = s0.structure_C + ZERO_CELSIUS_K
        first = {
            "structure_C": s0.structure_C,
            "bench_C": s0.bench_C,
            "oven_C": s0.oven_C,
            "heater_W": self.heater_W,
            "heater_saturated": self.heater_saturated,
            "heat_in_W": float(q_s[0] + q_b[0]) + self.heater_W if n else 0.0,
            "radiated_W": self._eps_sigma_A() * (ts0**4 - self._space4()),
        }
        rec = self._run(np.diff(t).tolist(), q_s[1:].tolist(), q_b[1:].tolist(), caps, heater_W, record=True)
        out = {"t_s": t}
        for key, values in rec.items():
            dtype = bool if key == "heater_saturated" else float
            out[key] = np.array([first[key]] + values, dtype=dtype)[:n]
        if n > 1:
            dts = np.diff(t)
            led = self.dissipated_J
            led["structure"] += float(d_s[1:] @ dts)
            led["bench"] += float(q_b[1:] @ dts)
            led["oven"] += float(out["heater_W"][1:] @ dts)
        return out

    def _eps_sigma_A(self) -> float:
        st = self.cfg.structure
        return st.emissivity * STEFAN_BOLTZMANN_W_PER_M2_K4 * st.area_m2

    def _space4(self) -> float:
        return self.cfg.environment.deep_space_K**4

    def _run(self, dts, q_structure, q_bench_list, caps, fixed_W, record=False):
        """The integrator: one linearly implicit Euler step per element (see module doc).

        ``q_structure`` is the structure's absorbed + dissipated heat per step, ``q_bench_list``
        the bench's dissipation per step [W].

        Written as one scalar loop over local variables because it runs ~1e6 times per
        simulated year; numpy per step would be ~10x slower for a 3x3 system.
        """
        cfg = self.cfg
        c_s = cfg.structure.heat_capacity_J_per_K
        c_b = cfg.bench.heat_capacity_J_per_K
        c_o = cfg.oven.heat_capacity_J_per_K
        g_sb = cfg.bench.conductance_to_structure_W_per_K
        g_bo = cfg.oven.conductance_to_bench_W_per_K
        esa = self._eps_sigma_A()
        space4 = self._space4()
        heater = self.heater
        max_W = heater.max_power_W
        set_K = heater.setpoint_C + ZERO_CELSIUS_K
        p_W, saturated = self.heater_W, self.heater_saturated
        s = self.state
        ts, tb, to = (s.structure_C + ZERO_CELSIUS_K, s.bench_C + ZERO_CELSIUS_K, s.oven_C + ZERO_CELSIUS_K)
        if record:
            r_s, r_b, r_o, r_p, r_sat, r_in, r_rad = [], [], [], [], [], [], []
        for dt, q_s, q_bench, avail in zip(dts, q_structure, q_bench_list, caps):
            limit = heater_limit_W(max_W, avail)
            ts3 = ts * ts * ts
            lin = 4.0 * esa * ts3
            rad0 = esa * (ts3 * ts - space4)
            cs, cb, co = c_s / dt, c_b / dt, c_o / dt
            # Rows of the tridiagonal system (off-diagonals are -g_sb and -g_bo).
            a11 = cs + lin + g_sb
            r1 = cs * ts + q_s - rad0 + lin * ts
            a22 = cb + g_sb + g_bo
            r2 = cb * tb + q_bench
            if fixed_W is None:
                # Heater law at the end of the step: P = I + K (T_set - T_o') (OvenHeater.law_W).
                k = heater.implicit_gain_W_per_K(dt)
                a33 = co + g_bo + k
                r3 = co * to + heater.integral_W + k * set_K
            else:
                p_W = min(limit, max(0.0, fixed_W))
                a33 = co + g_bo
                r3 = co * to + p_W
            # Eliminate the two end nodes into the bench row.
            u1, u3 = g_sb / a11, g_bo / a33
            tb_n = (r2 + u1 * r1 + u3 * r3) / (a22 - u1 * g_sb - u3 * g_bo)
            to_n = (r3 + g_bo * tb_n) / a33
            if fixed_W is None:
                err = set_K - to_n
                wanted = heater.law_W(err, dt)
                p_W = heater.settle(err, dt, limit)  # saturates; integrates only when unsaturated (anti-windup)
                saturated = p_W != wanted
                if saturated:
                    # Re-solve the oven row with the heater pinned at its limit (the integral stayed frozen).
                    a33 = co + g_bo
                    r3 = co * to + p_W
                    u3 = g_bo / a33
                    tb_n = (r2 + u1 * r1 + u3 * r3) / (a22 - u1 * g_sb - u3 * g_bo)
                    to_n = (r3 + g_bo * tb_n) / a33
            else:
                saturated = p_W != fixed_W
            ts_n = (r1 + g_sb * tb_n) / a11
            if record:
                r_s.append(ts_n - ZERO_CELSIUS_K)
                r_b.append(tb_n - ZERO_CELSIUS_K)
                r_o.append(to_n - ZERO_CELSIUS_K)
                r_p.append(p_W)
                r_sat.append(saturated)
                r_in.append(q_s + q_bench + p_W)
                r_rad.append(rad0 + lin * (ts_n - ts))
            ts, tb, to = ts_n, tb_n, to_n
        self.heater_W, self.heater_saturated = p_W, saturated
        self.state = ThermalState(ts - ZERO_CELSIUS_K, tb - ZERO_CELSIUS_K, to - ZERO_CELSIUS_K)
        if record:
            return {"structure_C": r_s, "bench_C": r_b, "oven_C": r_o, "heater_W": r_p, "heater_saturated": r_sat, "heat_in_W": r_in, "radiated_W": r_rad}
        return None
