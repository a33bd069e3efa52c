"""The satellite as SimPy processes: orbit events, thermal and power, disturbances.

:class:`Satellite` owns the physical state (thermal network, battery, bench) and its
processes, started when it is built: ``orbit_events`` turns eclipse and pass crossings into
SimPy events that other processes can wait on, and one process per vibration kind knocks
the fibre.

Stepping. The orbit, thermal and power models live on the ``mission.step_s`` grid: the
step starting at ``t_k`` holds the orbit sample at ``t_k``, advances the thermal network
(:class:`~mission.thermal.network.ThermalNetwork`, backward Euler, with the geometric
environment load at ``t_k`` and each load's electrical heat in its node) and the battery to
``t_k + dt``, moves the mount to its offset at ``t_k + dt`` and books uptime and pairs for
``[t_k, t_k + dt)`` with the bench as it is then (:meth:`Satellite._step`). Nothing outside
the satellite needs those steps one by one, so they are not SimPy events: the state is
advanced *lazily*, in batches, when something reads or changes it (:meth:`Satellite.sync`: a
monitor count, a controller request, a scheduler decision, a vibration event, a mode change,
the end of the run), each step by the same :meth:`Satellite._step` with scalar fast paths for
the bench. A reader at time ``t`` sees the steps that start at or before ``t``, as it does
when each step is an (urgent) SimPy event; that per-step engine is kept as
``stepping="reference"`` (what the tests compare the batches against).
"""

from __future__ import annotations

import math

import numpy as np
import simpy

from ..disturbances import Mount, clamp_to_travel, displacement, eclipse_exit_knock, poisson_gap_s
from ..power import Battery, load_W, node_dissipation_W
from ..source.model import SourceModel
from ..streams import CREEP, event_stream, stream
from ..thermal.loads import EnvironmentLoads
from ..thermal.network import ThermalNetwork
from .orbitdata import OrbitData

__all__ = ["Satellite", "MODES", "STEPPINGS"]

MODES = ("nominal", "aligning", "waiting")
STEPPINGS = ("batch", "reference")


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

    def __init__(self, env: simpy.Environment, scenario, orbit: OrbitData, model: SourceModel,
                 seed: int, duration_s: float, timeline: bool = True, stepping: str = "batch"):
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
        self.thermal = ThermalNetwork(scenario.thermal)
        # Sun, albedo (visible sunlit cap) and Earth IR on the structure, at any time t.
        self.loads = EnvironmentLoads.from_geometry(orbit.t_s, orbit.sunlit_fraction, orbit.albedo_view_factor,
                                                    orbit.earth_view_factor, scenario.thermal)
        self.battery = Battery.from_config(scenario.power)
        self.min_soc = scenario.schedule.min_soc if scenario.schedule.min_soc is not None else scenario.power.min_soc
        self.setpoint_C = scenario.thermal.oven.setpoint_C
        nominal_C = scenario.mission.nominal_temperature_C
        self.nominal_brightness = float(model.crystal.brightness_rel(self.setpoint_C if nominal_C is None else nominal_C))
        self.bench = model.bench(self.thermal.state.oven_C)
        self._brightness = model.crystal.brightness_rel_scalar  # scalar fast paths of the hot loop
        self._efficiency = model.coupling.efficiency_scalar
        self._peak = model.coupling.peak_efficiency
        self._rate_per_brightness = float(model.photon_rate_for_brightness(1.0))
        self.brightness = float(model.crystal.brightness_rel(self.thermal.state.oven_C))  # refreshed each step
        self._mode = "nominal"
        self.mount = Mount(scenario.disturbances, stream(seed, CREEP), self.step_s)
        self.shock_um = np.zeros(3)  # the mount's offset (creep + knocks) now
        self.travel_held_s = 0.0  # time the optimum rested on the end of the stage's travel
        self._held = False
        self.sunlit = float(orbit.sunlit_fraction[0])
        self.heater_W = self.thermal.heater_W
        self.heater_shed = False
        self.pending_alignment_s = 0.0  # alignment time since the last step, charged to the battery then
        # Ledgers the reports read.
        self.energy = {"alignment_Wh": 0.0, "heater_Wh": 0.0, "deficit_Wh": 0.0}
        # The battery's losses and any unserved load of a step are known only after it (the heater
        # is solved inside the thermal step): they are settled in the structure's heat of the next
        # step. Electrical energy delivered = thermal.dissipated_J + heat_owed_J at any time.
        self.heat_owed_J = 0.0
        self.uptime_s = {"all": 0.0, "pass": 0.0, "pass_total": 0.0}
        self.pairs_in_passes = 0.0
        self.min_soc_seen = self.battery.soc
        self.vibrations: list[dict] = []
        self.timeline: list[dict] = []
        self._next_sample_s = 0.0 if timeline else float("inf")
        self._t_step = 0.0  # start of the next step not yet taken (batch stepping)
        self.signals = {k: env.event() for k in ("eclipse_start", "eclipse_end", "pass_start", "pass_end")}
        self._refresh_bench()
        if timeline:  # the initial state, at t = 0; then one sample per timeline_step_s, at the end of a step
            self._sample(0.0)
            self._next_sample_s = scenario.mission.timeline_step_s
        if stepping == "reference":
            env.process(self.environment())
        env.process(self.orbit_events())
        for event in scenario.disturbances.events:
            rng = stream(seed, event_stream(event.name))
            if event.trigger == "poisson" and event.rate_per_day > 0:
                env.process(self.poisson_vibration(event, rng))
            elif event.trigger == "eclipse_exit":
                env.process(self.eclipse_exit_vibration(event, rng))

    # --- derived state ------------------------------------------------------------------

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
        self.pending_alignment_s += dt_s

    def relative_pair_rate(self) -> float:
        """Pairs delivered into the fibre relative to nominal (set point, perfect alignment)."""
        return self.brightness / self.nominal_brightness * self.bench.efficiency() / self.model.coupling.peak_efficiency

    def predicted_max_rate_hz(self) -> float:
        """The count rate at perfect alignment for the crystal temperature the oven reads [1/s]."""
        return self.bench.max_rate_hz

    def _refresh_bench(self) -> None:
        st = self.thermal.state
        offset, bright, rate, _ = self._bench_state(st.bench_C, st.oven_C, self.shock_um, self.bench.position)
        self.bench.optimum_offset_um = offset
        self.brightness = bright
        self.bench.source_rate_hz = rate

    # --- batch stepping -----------------------------------------------------------------

    def sync(self, until_s: float | None = None) -> None:
        """Take every step that starts at or before ``until_s`` (default: now) and is not taken yet."""
        if self.stepping != "batch":
            return
        until = self.env.now if until_s is None else until_s
        starts, dts = [], []
        t = self._t_step
        while t <= until and t < self.duration_s:
            dt = min(self.step_s, self.duration_s - t)  # the last step ends with the run
            starts.append(t)
            dts.append(dt)
            t = t + dt
        if starts:
            self._t_step = t
            self._batch(starts, dts)

    def _batch(self, starts: list[float], dts: list[float]) -> None:
        """Take the steps ``starts`` (lengths ``dts``) one after the other (:meth:`_step`)."""
        for t, dt in zip(starts, dts):
            self._step(t, dt)

    def _step(self, t: float, dt: float) -> None:
        """One step of the orbit, thermal, power and mount models from ``t``; book ``[t, t + dt)``.

        The same code serves both steppings (batches call it in a loop, the reference process
        once per SimPy event), so they differ only in when a step is taken.
        """
        cfg_p = self.scenario.power
        self.sunlit = sunlit = float(self.orbit.sunlit_fraction[self.orbit.index(t)])
        # Load shedding: below this charge the power system denies the oven heater.
        self.heater_shed = self.battery.soc <= cfg_p.heater_shed_soc
        # Alignment ran for pending_alignment_s of the last step: its average power heats the bench now.
        align_W = cfg_p.alignment_power_W * min(self.pending_alignment_s, dt) / dt
        self.pending_alignment_s = max(0.0, self.pending_alignment_s - dt)
        structure_W, bench_W = self.dissipation_W(align_W)
        owed_J, self.heat_owed_J = self.heat_owed_J, 0.0
        self.thermal.step(dt, absorbed_W=float(self.loads.absorbed_W(t)), structure_W=structure_W + owed_J / dt,
                          bench_W=bench_W, available_W=0.0 if self.heater_shed else None)
        self.heater_W = self.thermal.heater_W
        generation = cfg_p.array_power_sunlit_W * (0.0 if sunlit < 0.0 else (1.0 if sunlit > 1.0 else sunlit))
        led = self.battery.ledger
        losses0 = led.charge_loss_Wh + led.discharge_loss_Wh
        _, deficit = self.battery.step(dt, generation, load_W(cfg_p, self.heater_W, True, False) + align_W)
        self.heat_owed_J = (led.charge_loss_Wh + led.discharge_loss_Wh - losses0 - deficit) * 3600.0
        energy = self.energy
        energy["heater_Wh"] += self.heater_W * dt / 3600
        energy["deficit_Wh"] += deficit
        energy["alignment_Wh"] += align_W * dt / 3600
        if self.battery.soc < self.min_soc_seen:
            self.min_soc_seen = self.battery.soc
        self.shock_um = self.mount.offset_at(t + dt)
        st = self.thermal.state
        state = self._bench_state(st.bench_C, st.oven_C, self.shock_um, self.bench.position)
        self.bench.optimum_offset_um, self.brightness, self.bench.source_rate_hz = state[0], state[1], state[2]
        self._account(t, dt, state)
        if t + dt >= self._next_sample_s:  # a sample carries the state and the time it holds at: the step's end
            self._sample(t + dt)
            self._next_sample_s += self.scenario.mission.timeline_step_s

    def dissipation_W(self, alignment_W: float = 0.0) -> tuple[float, float]:
        """Electrical heat of the loads other than the heater: ``(structure_W, bench_W)`` [W].

        Args:
            alignment_W: the stage drivers' mean power over the interval [W] (on the bench).
        """
        return node_dissipation_W(self.scenario.power, self.scenario.thermal.bench.dissipation_W, alignment_W)

    def _bench_state(self, bench_C: float, oven_C: float, shock_um, position):
        """The optimum's offset, brightness, source rate and coupling for the given state (scalars).

        The same numbers the bench gives (:meth:`~mission.source.bench.Bench.efficiency`), from
        scalar closed forms (no numpy per call). The stage's travel is enforced: the optimum
        cannot leave what the stage reaches (end stops; ``self._held`` records it).
        """
        th = self.scenario.thermal.bench
        kx, ky, kz = th.expansion_um_per_K
        d = bench_C - th.reference_C
        offset = (kx * d + float(shock_um[0]), ky * d + float(shock_um[1]), kz * d + float(shock_um[2]))
        st, z0 = self.bench.stage, self.bench.z0_um
        inside = (offset[0] * offset[0] + offset[1] * offset[1] <= st.r_max_um * st.r_max_um
                  and st.z_min_um <= z0 + offset[2] <= st.z_max_um)
        self._held = not inside
        if not inside:  # on an end stop (rare): the full clamp
            clamped, _ = clamp_to_travel(np.asarray(offset), z0, st)
            offset = (float(clamped[0]), float(clamped[1]), float(clamped[2]))
        bright = self._brightness(oven_C)
        rate = bright * self._rate_per_brightness
        r, thet, z = position
        x, y = r * math.cos(thet), r * math.sin(thet)
        eff = self._efficiency(x - offset[0], y - offset[1], z - offset[2])
        return offset, bright, rate, eff

    # --- processes ----------------------------------------------------------------------

    def environment(self):
        """The reference stepping: one SimPy event per ``step_s`` (:meth:`_step`)."""
        while self.env.now < self.duration_s:
            dt = min(self.step_s, self.duration_s - self.env.now)  # the last step ends with the run
            self._step(float(self.env.now), dt)
            # A step is taken before anything else that happens at its start (as a batch reader
            # at t sees the step starting at t): an urgent event, not a normal timeout.
            tick = self.env.event()
            tick._ok, tick._value = True, None
            self.env.schedule(tick, simpy.core.URGENT, dt)
            yield tick

    def flush(self) -> None:
        """At the end of a run: take the last steps; book the alignment energy spent since the last one."""
        self.sync(self.duration_s)
        self.energy["alignment_Wh"] += self.scenario.power.alignment_power_W * self.pending_alignment_s / 3600
        self.pending_alignment_s = 0.0

    def _account(self, t: float, dt: float, state: tuple) -> None:
        """Book ``[t, t + dt)`` with the bench as ``state`` (:meth:`_bench_state` after the step) says."""
        _, bright, rate, eff = state
        rel = bright / self.nominal_brightness * eff / self._peak
        ok = rel >= 0.9
        up = self.uptime_s
        if ok:
            up["all"] += dt
        if self._held:
            self.travel_held_s += dt
        seen = self.orbit.pass_overlap_s(t, t + dt)  # the exact time in passes, not whole steps
        if seen > 0.0:
            up["pass_total"] += seen
            if ok:
                up["pass"] += seen
            self.pairs_in_passes += rate * eff * seen

    def _sample(self, t: float) -> None:
        s = self.thermal.state
        _, bright, _, eff = self._bench_state(s.bench_C, s.oven_C, self.shock_um, self.bench.position)
        dx, dy, dz = self.bench.optimum_offset_um
        r, th, z = self.bench.position
        self.timeline.append({
            "time_s": float(t), "sunlit_fraction": self.sunlit, "in_pass": self.orbit.in_pass(t),
            "structure_C": s.structure_C, "bench_C": s.bench_C, "oven_C": s.oven_C, "heater_W": self.heater_W,
            "state_of_charge": self.battery.soc, "optimum_dx_um": dx, "optimum_dy_um": dy, "optimum_dz_um": dz,
            "fibre_r_um": r, "fibre_theta_rad": th, "fibre_z_um": z, "coupling_efficiency": eff,
            "brightness_rel": bright, "pair_rate_rel": bright / self.nominal_brightness * eff / self._peak,
            "mode": self._mode,
        })

    def orbit_events(self):
        """Fire ``signals[kind]`` at each eclipse and pass crossing (then re-arm it)."""
        for ev in self.orbit.events:
            if ev.t_s > self.duration_s:
                break
            if ev.t_s > self.env.now:
                yield self.env.timeout(ev.t_s - self.env.now)
            old = self.signals[ev.kind]
            self.signals[ev.kind] = self.env.event()
            old.succeed(ev)

    def knock(self, name: str, dxyz: np.ndarray) -> None:
        """Knock the mount (a vibration event): the optimum moves by ``dxyz``, then relaxes back."""
        self.sync()
        self.mount.knock(self.env.now, dxyz)
        self.shock_um = self.mount.offset_at(self.env.now)
        self._refresh_bench()
        self.vibrations.append({"time_s": float(self.env.now), "event": name, "dx_um": float(dxyz[0]),
                                "dy_um": float(dxyz[1]), "dz_um": float(dxyz[2])})

    def poisson_vibration(self, event, rng: np.random.Generator):
        """A Poisson process of one vibration kind (its own stream: same draws as :func:`poisson_knocks`)."""
        while True:
            yield self.env.timeout(poisson_gap_s(event, rng))
            self.knock(event.name, displacement(event, rng))

    def eclipse_exit_vibration(self, event, rng: np.random.Generator):
        """The thermal snap as the structure comes out of eclipse (drawn at every exit, fired with its probability)."""
        while True:
            yield self.signals["eclipse_end"]
            d = eclipse_exit_knock(event, rng)
            if d is not None:
                self.knock(event.name, d)
