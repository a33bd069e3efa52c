"""The satellite as SimPy processes over its subsystem models.

:class:`Satellite` is the thin process layer, on simpy's pattern of a small scheduler beside
small resource classes. It owns the subsystems, each with one job and its own config section:

* the thermal network (:class:`~mission.thermal.network.ThermalNetwork`, ``thermal``) and its
  environment loads (:class:`~mission.thermal.loads.EnvironmentLoads`: Sun, albedo, Earth IR);
* the power system (:class:`~mission.engine.power_system.PowerSystem`, ``power``): the array,
  load shedding, the battery;
* the mount (:class:`~mission.disturbances.Mount`, ``disturbances``): creep and knocks;
* the payload (:class:`~mission.engine.payload.Payload`, ``source`` / ``bench``): the bench, the
  brightness, the coupling, the one pair-rate function;
* the recorder (:class:`~mission.engine.recorder.Recorder`): the ledgers and the timeline;

and starts the processes (:mod:`~mission.engine.processes`): ``orbit_events`` turns eclipse and
pass crossings into SimPy events that other processes can wait on, and one process per
vibration kind knocks the mount.

Stepping. The orbit, thermal and power models live on the ``mission.step_s`` grid: the step
starting at ``t_k`` holds the orbit sample at ``t_k``, advances the thermal network (backward
Euler, with the geometric environment load at ``t_k`` and each load's electrical heat in its
node) and the battery to ``t_k + dt``, moves the mount to its offset at ``t_k + dt`` and books
uptime and pairs for ``[t_k, t_k + dt)`` with the bench as it is then (:meth:`Satellite._step`).
Nothing outside the satellite needs those steps one by one, so they are not SimPy events: the
state is advanced *lazily*, in batches, when something reads or changes it
(:meth:`Satellite.sync`: a monitor count, a controller request, a scheduler decision, a
vibration event, a mode change, the end of the run), each step by the same
:meth:`Satellite._step`. A reader at time ``t`` sees the steps that start at or before ``t``,
as it does when each step is an (urgent) SimPy event; that per-step engine is kept as
``stepping="reference"`` (what the tests compare the batches against).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import simpy

from ..constants import EARTH_MEAN_RADIUS_M
from ..disturbances import Mount
from ..orbit.attitude import array_cosine, face_areas_towards_m2
from ..source.model import SourceModel
from ..streams import CREEP, stream
from ..thermal.loads import EnvironmentLoads
from ..thermal.network import ThermalNetwork
from .orbitdata import OrbitData
from .payload import Payload
from .power_system import PowerSystem
from .processes import orbit_events, reference_steps, start_vibrations
from .recorder import Recorder

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["Satellite", "MODES", "STEPPINGS"]

MODES = ("nominal", "aligning", "waiting")
STEPPINGS = ("batch", "reference")


def _or_one(values):
    return 1.0 if values is None else values


def structure_areas_m2(structure, orbit: OrbitData) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The structure's bare area towards the Sun and ``sum_i A_i F_i`` towards the Earth per orbit sample
    (:func:`~mission.orbit.attitude.face_areas_towards_m2`); ``(None, None)`` for an orbit without the body
    vectors (the orbit-mean areas then apply)."""
    if orbit.sun_body is None or orbit.nadir_body is None or orbit.earth_view_factor is None:
        return None, None
    radius_m = EARTH_MEAN_RADIUS_M / np.sqrt(orbit.earth_view_factor)  # F = (R/r)^2 of a nadir plate
    return face_areas_towards_m2(structure.face_areas_m2, orbit.sun_body, orbit.nadir_body, radius_m, EARTH_MEAN_RADIUS_M)


def environment_loads(th, orbit: OrbitData) -> EnvironmentLoads:
    """Sun, albedo (visible sunlit cap) and Earth IR on the structure, at any time t; each face's area
    towards the Sun and the Earth follows the attitude, the Sun's terms its distance (``th``: the thermal config)."""
    sun_area, earth_area = structure_areas_m2(th.structure, orbit)
    return EnvironmentLoads.from_geometry(
        orbit.t_s,
        orbit.sunlit_fraction,
        orbit.albedo_view_factor,
        orbit.earth_view_factor,
        th,
        sun_area_m2=sun_area,
        earth_area_view_m2=earth_area,
        distance_factor=_or_one(orbit.sun_distance_factor),
    )


def array_generation_W(power: PowerSystem, array, orbit: OrbitData) -> list[float]:
    """The array's output at each orbit sample [W]: its cosine of incidence and the Sun's distance included
    (``array``: the power config's array section)."""
    cos = 1.0 if orbit.sun_body is None else array_cosine(orbit.sun_body, array.pointing, array.normal_body)
    return power.array_output_W(orbit.sunlit_fraction, cos, _or_one(orbit.sun_distance_factor))


class Satellite:
    """The physical satellite and its source, stepped on the SimPy clock.

    Args:
        env: the SimPy environment.
        scenario: the validated scenario.
        orbit: the precomputed orbit.
        model: the source model (crystal, coupling, detector, stage).
        seed: the run's seed; the creep and each event kind draw from their own named stream of it.
        duration_s: how long the run lasts [s].
        timeline: whether to sample ``timeline`` (off for long sweep tasks: it grows with the run).
        stepping: ``"batch"`` (lazy batches, see the module docstring) or ``"reference"`` (one
            SimPy event per step).
    """

    def __init__(
        self,
        env: simpy.Environment,
        scenario: Scenario,
        orbit: OrbitData,
        model: SourceModel,
        seed: int,
        duration_s: float,
        timeline: bool = True,
        stepping: str = "batch",
    ):
        if stepping not in STEPPINGS:
            raise ValueError(f"Satellite: stepping must be one of {STEPPINGS}, got {stepping!r}")
        self.env = env
        self.scenario = scenario
        self.orbit = orbit
        self.model = model
        self.seed = seed
        self.duration_s = duration_s
        self.step_s = scenario.mission.step_s
        self.stepping = stepping
        th, sched = scenario.thermal, scenario.schedule
        self.thermal = ThermalNetwork(th)
        self.loads = environment_loads(th, orbit)
        floor = sched.min_soc if sched.min_soc is not None else scenario.power.min_soc
        self.power = PowerSystem(scenario.power, th.bench.dissipation_W, floor)
        self._generation_W = array_generation_W(self.power, scenario.power.array, orbit)
        nominal_C = scenario.mission.nominal_temperature_C
        self.payload = Payload(model, th.bench, th.oven.setpoint_C if nominal_C is None else nominal_C, self.thermal.state.oven_C)
        self.bench = self.payload.bench
        self.mount = Mount(scenario.disturbances, stream(seed, CREEP), self.step_s)
        self.shock_um = np.zeros(3)  # the mount's offset (creep + knocks) now
        self.recorder = Recorder(orbit, scenario.mission.timeline_step_s, timeline)
        self._mode = "nominal"
        self.sunlit = float(orbit.sunlit_fraction[0])
        self.heater_W = self.thermal.heater_W
        self._t_step = 0.0  # start of the next step not yet taken (batch stepping)
        self.signals = {k: env.event() for k in ("eclipse_start", "eclipse_end", "pass_start", "pass_end")}
        self.payload.step(self.thermal.state.bench_C, self.thermal.state.oven_C, self.shock_um)
        if timeline:  # the initial state, at t = 0
            self._sample(0.0)
        if stepping == "reference":
            env.process(reference_steps(env, duration_s, self.step_s, self._step))
        env.process(orbit_events(env, orbit, duration_s, self.signals))
        start_vibrations(env, scenario.disturbances.events, seed, self.knock, self.signals)

    # --- what the engine's other parts read -------------------------------------------

    @property
    def in_pass(self) -> bool:
        return self.orbit.in_pass(self.env.now)

    @property
    def mode(self) -> str:
        """``nominal``, ``aligning`` or ``waiting`` (the timeline records it)."""
        return self._mode

    @mode.setter
    def mode(self, value: str) -> None:
        self.sync()  # the steps before now were taken in the old mode
        self._mode = value

    def add_alignment_s(self, dt_s: float) -> None:
        """Alignment that starts now and lasts ``dt_s``: charged to the battery at the next steps."""
        self.sync()
        self.power.add_alignment_s(dt_s)

    def true_max_rate_hz(self) -> float:
        """The world's count rate at perfect alignment now [1/s]: the truth, which no controller, monitor or
        scheduler reads (the on-board estimate, :class:`~mission.controllers.onboard.OnboardEstimate`, starts
        from it once: the ground calibration's outcome, with its bias)."""
        return self.bench.max_rate_hz

    # --- stepping -----------------------------------------------------------------------

    def sync(self, until_s: float | None = None) -> None:
        """Take every step that starts at or before ``until_s`` (default: now) and is not taken yet."""
        if self.stepping != "batch":
            return
        until = self.env.now if until_s is None else until_s
        t, step = self._t_step, self._step
        while t <= until and t < self.duration_s:
            dt = min(self.step_s, self.duration_s - t)  # the last step ends with the run
            step(t, dt)
            t = t + dt
        self._t_step = t

    def _step(self, t: float, dt: float) -> None:
        """One step of every subsystem from ``t``; book ``[t, t + dt)``.

        The same code serves both steppings (batches call it in a loop, the reference process
        :func:`~mission.engine.processes.reference_steps` once per SimPy event), so they differ only
        in when a step is taken.
        """
        i = self.orbit.index(t)
        self.sunlit = float(self.orbit.sunlit_fraction[i])
        power = self.power
        align_W = power.begin_step(dt)
        structure_W, bench_W = power.heat_W(align_W, dt)
        self.thermal.step(dt, absorbed_W=float(self.loads.absorbed_W(t)), structure_W=structure_W, bench_W=bench_W, available_W=power.heater_available_W)
        self.heater_W = self.thermal.heater_W
        deficit = power.step(dt, self._generation_W[i], self.heater_W, align_W)
        self.recorder.book_energy(dt, self.heater_W, deficit, align_W)
        self.shock_um = self.mount.offset_at(t + dt)
        st = self.thermal.state
        _, bright, rate, eff = self.payload.step(st.bench_C, st.oven_C, self.shock_um, t + dt)
        self.recorder.book(t, dt, self.payload.relative_pair_rate(bright, eff), rate * eff, self.payload.held)
        if self.recorder.due(t + dt):  # a sample carries the state and the time it holds at: the step's end
            self._sample(t + dt)

    def flush(self) -> None:
        """At the end of a run: take the last steps; book the alignment energy spent since the last one."""
        self.sync(self.duration_s)
        self.recorder.energy["alignment_Wh"] += self.power.flush_alignment_Wh()

    def _sample(self, t: float) -> None:
        # Every column at t itself: the orbit sample at t (a step's own sunlit fraction is its start's).
        sunlit = float(self.orbit.sunlit_fraction[self.orbit.index(t)])
        self.recorder.sample(t, sunlit, self.orbit.in_pass(t), self.thermal.state, self.heater_W, self.power.soc, self.payload, self.shock_um, self._mode)

    # --- processes ----------------------------------------------------------------------

    def knock(self, name: str, dxyz: np.ndarray) -> None:
        """Knock the mount (a vibration event): the optimum moves by ``dxyz``, then relaxes back."""
        self.sync()
        self.mount.knock(self.env.now, dxyz)
        self.shock_um = self.mount.offset_at(self.env.now)
        st = self.thermal.state
        self.payload.step(st.bench_C, st.oven_C, self.shock_um, float(self.env.now))
        self.recorder.vibration(self.env.now, name, dxyz)
