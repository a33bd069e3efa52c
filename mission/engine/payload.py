"""The payload subsystem: the source on its bench, as the engine steps it.

:class:`Payload` owns the :class:`~mission.source.bench.Bench` (the stage, the fibre's position,
the optimum's offset, the source rate) and turns the thermal and mount state of a step into the
bench's state: the optimum's offset (the bench's thermal expansion,
:func:`~mission.thermal.network.fibre_offset_um`, plus the mount's creep and knocks, held inside
the stage's travel), the crystal's brightness at the oven's temperature and the coupling
efficiency at the fibre's position. Every number is the physics modules' own (their scalar fast
paths: no numpy per call in the hot loop). :meth:`Payload.relative_pair_rate` is the one
definition of the delivered pair rate relative to nominal, and
:data:`~mission.metrics.UPTIME_THRESHOLD` the one threshold for "up".
"""

from __future__ import annotations

import math

import numpy as np

from ..disturbances import clamp_to_travel
from ..source.model import SourceModel
from ..thermal.config import BenchNodeConfig
from ..thermal.network import fibre_offset_um

__all__ = ["Payload", "BenchState"]

#: ``(optimum offset (dx, dy, dz) [um], brightness (relative), source rate [1/s], coupling efficiency)``
BenchState = tuple[tuple[float, float, float], float, float, float]


class Payload:
    """The source and its bench, stepped with the oven's and the bench's temperatures.

    Args:
        model: the source model (crystal, coupling, detector, stage).
        thermal_bench: the bench's thermal section (its expansion coefficients and reference).
        nominal_C: the temperature whose brightness counts as nominal [degC].
        oven_C: the oven's temperature at the start [degC].
    """

    def __init__(self, model: SourceModel, thermal_bench: BenchNodeConfig, nominal_C: float, oven_C: float):
        self.model = model
        self.thermal_bench = thermal_bench
        # The world's bench: tilt and aberration when the scenario has them (issue 22); the ideal
        # Gaussian bench, with the same numbers as before, when it has none.
        self.bench = model.bench(oven_C, world=True)
        self.world = self.bench.world
        self.nominal_brightness = float(model.crystal.brightness_rel(nominal_C))
        self._brightness = model.crystal.brightness_rel_scalar
        self._efficiency = model.coupling.efficiency_scalar
        # Nominal = the bench as built and aligned on the ground (the world's peak at its static tilt).
        self._peak = self.bench.peak_efficiency()
        self._rate_per_brightness = float(model.photon_rate_for_brightness(1.0))
        self._drifts = model.pump_ageing_per_s != 0.0 or model.detector_change_per_s != 0.0
        self._tilt = self.bench.tilt_rad  # the tilt of the last state
        if self.world is not None:
            self._world_efficiency = self.world.efficiency_scalar
        self.t_s = 0.0  # the time of the last step's state (the world's slow drifts)
        self.brightness = float(model.crystal.brightness_rel(oven_C))
        self.held = False  # whether the optimum rests on an end of the stage's travel
        self._last: tuple | None = None  # the last step's inputs and state (state_now)

    def relative_pair_rate(self, brightness: float, efficiency: float) -> float:
        """Pairs delivered into the fibre relative to nominal (the nominal temperature, perfect alignment)."""
        return brightness / self.nominal_brightness * efficiency / self._peak

    def tilt_rad(self, bench_C: float, shock_um) -> tuple[float, float]:
        """The beam-to-fibre tilt for this bench temperature and mount offset [rad] (0 on the ideal bench):
        :meth:`~mission.source.model.SourceModel.tilt_rad`."""
        if self.world is None:
            return 0.0, 0.0
        return self.model.tilt_rad(bench_C, self.thermal_bench.reference_C, shock_um)

    def state(self, bench_C: float, oven_C: float, shock_um, t_s: float | None = None) -> BenchState:
        """The bench's state for these temperatures and mount offset, with the fibre where it is now.

        The stage's travel is enforced: the optimum cannot leave what the stage reaches (end stops;
        :attr:`held` records it). On the world's bench the tilt (:meth:`tilt_rad`) and the lens's
        focus shift enter too, and the source rate follows the pump's ageing and the detector's
        change by ``t_s`` (default: the last step's time).
        """
        th = self.thermal_bench
        ex, ey, ez = fibre_offset_um(bench_C, th.reference_C, th.expansion_um_per_K)
        world = self.world
        if world is not None:
            ez += self.model.focus_shift_um(bench_C, th.reference_C)
        offset = (ex + float(shock_um[0]), ey + float(shock_um[1]), ez + float(shock_um[2]))
        bench = self.bench
        st, z0 = bench.stage, bench.z0_um
        inside = offset[0] * offset[0] + offset[1] * offset[1] <= st.r_max_um * st.r_max_um and st.z_min_um <= z0 + offset[2] <= st.z_max_um
        self.held = not inside
        if not inside:  # on an end stop (rare): the full clamp
            clamped, _ = clamp_to_travel(np.asarray(offset), z0, st)
            offset = (float(clamped[0]), float(clamped[1]), float(clamped[2]))
        bright = self._brightness(oven_C)
        rate = bright * self._rate_per_brightness
        if self._drifts:
            rate *= self.model.world_rate_factor(self.t_s if t_s is None else t_s)
        r, thet, z = bench.position
        x, y = r * math.cos(thet), r * math.sin(thet)
        if world is None:
            eff = self._efficiency(x - offset[0], y - offset[1], z - offset[2])
        else:
            self._tilt = tx, ty = self.tilt_rad(bench_C, shock_um)
            eff = self._world_efficiency(x - offset[0], y - offset[1], z - offset[2], tx, ty)
        return offset, bright, rate, eff

    def step(self, bench_C: float, oven_C: float, shock_um, t_s: float | None = None) -> BenchState:
        """Move the bench to its state for these temperatures and mount offset (at time ``t_s``); return that state."""
        if t_s is not None:
            self.t_s = t_s
        state = self.state(bench_C, oven_C, shock_um)
        self.bench.optimum_offset_um, self.brightness, self.bench.source_rate_hz = state[0], state[1], state[2]
        if self.world is not None:
            self.bench.tilt_rad = self._tilt
        self._last = (bench_C, oven_C, shock_um, self.t_s, self.bench.position, self.held, state)
        return state

    def state_now(self, bench_C: float, oven_C: float, shock_um) -> BenchState:
        """:meth:`state` at the last step's time: that step's own state when its inputs are these and the fibre
        has not moved since (a timeline sample taken right after its step: the same numbers, computed once)."""
        last = self._last
        if last is not None and last[2] is shock_um and last[4] is self.bench.position and last[0] == bench_C and last[1] == oven_C and last[3] == self.t_s:
            self.held = last[5]
            return last[6]
        return self.state(bench_C, oven_C, shock_um)
