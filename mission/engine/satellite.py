"""The satellite as SimPy processes: orbit events, thermal and power, disturbances.

:class:`Satellite` owns the physical state (thermal network, battery, bench) and its
processes, started when it is built: ``orbit_events`` turns eclipse and pass crossings into
SimPy events that other processes can wait on, and one process per vibration kind knocks
the fibre.

Stepping. The orbit, thermal and power models live on the ``mission.step_s`` grid: the
step starting at ``t_k`` holds the orbit sample at ``t_k``, advances the thermal network
(:class:`~mission.thermal.network.ThermalNetwork`, backward Euler) and the battery to
``t_k + dt``, adds the creep of ``dt`` and books uptime and pairs for ``[t_k, t_k + dt)``
with the bench as it is then. Nothing outside the satellite needs those steps one by one, so
they are not SimPy events: the state is advanced *lazily*, in batches, when something reads
or changes it (:meth:`Satellite.sync`: a monitor count, a controller request, a scheduler
decision, a vibration event, a mode change, the end of the run). A batch runs the thermal
network as one scalar loop, the battery as another, and the bench, the brightness, the
coupling and the accounting as numpy arrays over the batch. A reader at time ``t`` sees the
steps that start at or before ``t``, as it does when each step is an (urgent) SimPy event; the per-step
engine is kept as ``stepping="reference"`` (the 30-s reference the tests compare against).
"""

from __future__ import annotations

import math

import numpy as np
import simpy

from ..disturbances import displacement
from ..power import Battery, load_W, solar_power_W
from ..source.model import SourceModel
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
        rng: this run's random stream for vibration events (its own, split from the run's seed);
            the creep draws from a stream spawned from it, so both steppings see the same mission.
        duration_s: how long the run lasts [s].
        stepping: ``"batch"`` (lazy batches, see the module docstring) or ``"reference"`` (one
            SimPy event per step).
    """

    def __init__(self, env: simpy.Environment, scenario, orbit: OrbitData, model: SourceModel,
                 rng: np.random.Generator, duration_s: float, stepping: str = "batch"):
        if stepping not in STEPPINGS:
            raise ValueError(f"Satellite: stepping must be one of {STEPPINGS}, got {stepping!r}")
        self.env = env
        self.scenario = scenario
        self.orbit = orbit
        self.model = model
        self.rng = rng
        self.creep_rng = rng.spawn(1)[0]  # its own stream: batches may draw many steps at once
        self.duration_s = duration_s
        self.step_s = scenario.mission.step_s
        self.stepping = stepping
        self.thermal = ThermalNetwork(scenario.thermal)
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
        self.shock_um = np.zeros(3)  # vibration + creep, accumulated
        self.sunlit = float(orbit.sunlit_fraction[0])
        self.heater_W = self.thermal.heater_W
        self.heater_shed = False
        self.pending_alignment_s = 0.0  # alignment time since the last step, charged to the battery then
        # Ledgers the reports read.
        self.energy = {"alignment_Wh": 0.0, "heater_Wh": 0.0, "deficit_Wh": 0.0}
        self.uptime_s = {"all": 0.0, "pass": 0.0, "pass_total": 0.0}
        self.pairs_in_passes = 0.0
        self.min_soc_seen = self.battery.soc
        self.vibrations: list[dict] = []
        self.timeline: list[dict] = []
        self._next_sample_s = 0.0
        self._t_step = 0.0  # start of the next step not yet taken (batch stepping)
        self.signals = {k: env.event() for k in ("eclipse_start", "eclipse_end", "pass_start", "pass_end")}
        self._refresh_bench()
        if stepping == "reference":
            env.process(self.environment())
        env.process(self.orbit_events())
        for event in scenario.disturbances.events:
            if event.trigger == "poisson" and event.rate_per_day > 0:
                env.process(self.poisson_vibration(event))
            elif event.trigger == "eclipse_exit":
                env.process(self.eclipse_exit_vibration(event))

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
        """Steps ``starts`` (lengths ``dts``): thermal and battery in scalar loops, the bench in arrays."""
        sc, cfg_p = self.scenario, self.scenario.power
        n = len(starts)
        sun_grid, index = self.orbit.sunlit_fraction, self.orbit.index
        sun = [float(sun_grid[index(t)]) for t in starts]
        array_W = cfg_p.array_power_sunlit_W  # solar_power_W, inline
        gens = [array_W * (0.0 if f < 0.0 else (1.0 if f > 1.0 else f)) for f in sun]
        temps_s, temps_b, temps_o, heat = [], [], [], []
        battery, thermal = self.battery, self.thermal
        base_W = load_W(cfg_p, 0.0, True, False)
        shed_soc, align_P = cfg_p.heater_shed_soc, cfg_p.alignment_power_W
        energy, soc_seen = self.energy, []
        j = 0
        while j < n:
            # Load shedding: below this charge the power system denies the oven heater. The
            # thermal run assumes the shed state of step j holds; the battery loop checks it.
            shed = battery.soc <= shed_soc
            snap = (thermal.state, thermal.heater.integral_W, thermal.heater_W, thermal.heater_saturated)
            caps = [0.0 if shed else None] * (n - j)
            rec = thermal._run(dts[j:], sun[j:], caps, None, record=True)
            k = j
            while k < n:
                if k > j and (battery.soc <= shed_soc) != shed:
                    break
                dt, p_W = dts[k], rec["heater_W"][k - j]
                align_W = align_P * min(self.pending_alignment_s, dt) / dt
                self.pending_alignment_s = max(0.0, self.pending_alignment_s - dt)
                _, deficit = battery.step(dt, gens[k], base_W + p_W + align_W)
                energy["heater_Wh"] += p_W * dt / 3600
                energy["deficit_Wh"] += deficit
                energy["alignment_Wh"] += align_W * dt / 3600
                soc = battery.soc
                soc_seen.append(soc)
                if soc < self.min_soc_seen:
                    self.min_soc_seen = soc
                k += 1
            m = k - j
            if k < n:  # the shed state changed at step k: redo the thermal run up to it, then go on
                thermal.state, thermal.heater.integral_W, thermal.heater_W, thermal.heater_saturated = snap
                thermal._run(dts[j:k], sun[j:k], caps[:m], None)
            temps_s += rec["structure_C"][:m]
            temps_b += rec["bench_C"][:m]
            temps_o += rec["oven_C"][:m]
            heat += rec["heater_W"][:m]
            self.heater_shed = shed
            j = k
        self.sunlit = sun[-1]
        self.heater_W = heat[-1]
        # The bench, step by step: thermal drift + vibration + creep, brightness, coupling, accounting.
        up = self.uptime_s
        pos = self.bench.position
        in_pass = self.orbit.in_pass
        sample_dt = sc.mission.timeline_step_s
        creep = self._creep_steps(dts)
        for k in range(n):
            dt = dts[k]
            shock = self.shock_um = self.shock_um + creep[k]
            offset, bright, rate, eff = self._bench_state(temps_b[k], temps_o[k], shock, pos)
            rel = bright / self.nominal_brightness * eff / self._peak
            ok = rel >= 0.9
            if ok:
                up["all"] += dt
            passing = in_pass(starts[k])
            if passing:
                up["pass_total"] += dt
                if ok:
                    up["pass"] += dt
                self.pairs_in_passes += rate * eff * dt
            if starts[k] >= self._next_sample_s:
                self.timeline.append({
                    "time_s": float(starts[k]), "sunlit_fraction": sun[k], "in_pass": passing,
                    "structure_C": temps_s[k], "bench_C": temps_b[k], "oven_C": temps_o[k], "heater_W": heat[k],
                    "state_of_charge": soc_seen[k], "optimum_dx_um": offset[0],
                    "optimum_dy_um": offset[1], "optimum_dz_um": offset[2],
                    "fibre_r_um": pos[0], "fibre_theta_rad": pos[1], "fibre_z_um": pos[2], "coupling_efficiency": eff,
                    "brightness_rel": bright, "pair_rate_rel": rel, "mode": self._mode,
                })
                self._next_sample_s += sample_dt
        self.bench.optimum_offset_um = offset
        self.brightness = bright
        self.bench.source_rate_hz = rate

    def _creep_steps(self, dts: list[float]) -> np.ndarray:
        """The mount's creep over consecutive steps of lengths ``dts``: ``(len(dts), 3)`` increments [um].

        One draw per step from the creep stream, all steps of a batch in one call (the same numbers
        as :func:`~mission.disturbances.drift_step` step by step: a ``Generator`` draws its normals
        one after the other). A bounded (Ornstein-Uhlenbeck) offset would advance exactly over
        each ``dt`` here, from the offset it keeps.
        """
        sigma = self.scenario.disturbances.drift_um_per_sqrt_h
        if sigma == 0:
            return np.zeros((len(dts), 3))
        scale = sigma * np.sqrt(np.asarray(dts, dtype=float) / 3600.0)
        return self.creep_rng.normal(0.0, scale[:, None], (len(dts), 3))

    def _bench_state(self, bench_C: float, oven_C: float, shock_um, position):
        """The optimum's offset, brightness, source rate and coupling for the given state (scalars).

        The same numbers the bench gives (:meth:`~mission.source.bench.Bench.efficiency`), from
        scalar closed forms (no numpy per call).
        """
        th = self.scenario.thermal.bench
        kx, ky, kz = th.expansion_um_per_K
        d = bench_C - th.reference_C
        offset = (kx * d + float(shock_um[0]), ky * d + float(shock_um[1]), kz * d + float(shock_um[2]))
        bright = self._brightness(oven_C)
        rate = bright * self._rate_per_brightness
        r, thet, z = position
        x, y = r * math.cos(thet), r * math.sin(thet)
        eff = self._efficiency(x - offset[0], y - offset[1], z - offset[2])
        return offset, bright, rate, eff

    # --- processes ----------------------------------------------------------------------

    def environment(self):
        """The reference stepping: one SimPy event per ``step_s``; sample the timeline."""
        cfg_p = self.scenario.power
        while self.env.now < self.duration_s:
            dt = min(self.step_s, self.duration_s - self.env.now)  # the last step ends with the run
            i = self.orbit.index(self.env.now)
            self.sunlit = float(self.orbit.sunlit_fraction[i])
            # Load shedding: below this charge the power system denies the oven heater.
            self.heater_shed = self.battery.soc <= cfg_p.heater_shed_soc
            self.thermal.step(dt, self.sunlit, available_W=0.0 if self.heater_shed else None)
            self.heater_W = self.thermal.heater_W
            generation = float(solar_power_W(self.sunlit, cfg_p))
            # Alignment ran for pending_alignment_s of the last step: charge its average power.
            align_W = cfg_p.alignment_power_W * min(self.pending_alignment_s, dt) / dt
            self.pending_alignment_s = max(0.0, self.pending_alignment_s - dt)
            _, deficit = self.battery.step(dt, generation, load_W(cfg_p, self.heater_W, True, False) + align_W)
            self.energy["heater_Wh"] += self.heater_W * dt / 3600
            self.energy["deficit_Wh"] += deficit
            self.energy["alignment_Wh"] += align_W * dt / 3600
            self.min_soc_seen = min(self.min_soc_seen, self.battery.soc)
            self.shock_um = self.shock_um + self._creep_steps([dt])[0]
            self._refresh_bench()
            self._account(dt)
            if self.env.now >= self._next_sample_s:
                self._sample()
                self._next_sample_s += self.scenario.mission.timeline_step_s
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

    def _account(self, dt: float) -> None:
        st = self.thermal.state
        _, bright, _, eff = self._bench_state(st.bench_C, st.oven_C, self.shock_um, self.bench.position)
        rel = bright / self.nominal_brightness * eff / self._peak
        ok = rel >= 0.9
        self.uptime_s["all"] += dt if ok else 0.0
        if self.in_pass:
            self.uptime_s["pass_total"] += dt
            self.uptime_s["pass"] += dt if ok else 0.0
            self.pairs_in_passes += self.bench.source_rate_hz * eff * dt

    def _sample(self) -> None:
        s = self.thermal.state
        _, bright, _, eff = self._bench_state(s.bench_C, s.oven_C, self.shock_um, self.bench.position)
        dx, dy, dz = self.bench.optimum_offset_um
        r, th, z = self.bench.position
        self.timeline.append({
            "time_s": float(self.env.now), "sunlit_fraction": self.sunlit, "in_pass": self.in_pass,
            "structure_C": s.structure_C, "bench_C": s.bench_C, "oven_C": s.oven_C, "heater_W": self.heater_W,
            "state_of_charge": self.battery.soc, "optimum_dx_um": dx, "optimum_dy_um": dy, "optimum_dz_um": dz,
            "fibre_r_um": r, "fibre_theta_rad": th, "fibre_z_um": z, "coupling_efficiency": eff,
            "brightness_rel": bright, "pair_rate_rel": bright / self.nominal_brightness * eff / self._peak, "mode": self.mode,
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
        """Displace the optimum by a vibration event."""
        self.sync()
        self.shock_um = self.shock_um + dxyz
        self._refresh_bench()
        self.vibrations.append({"time_s": float(self.env.now), "event": name, "dx_um": float(dxyz[0]),
                                "dy_um": float(dxyz[1]), "dz_um": float(dxyz[2])})

    def poisson_vibration(self, event):
        """A Poisson process of one vibration kind."""
        mean_gap = 86400.0 / event.rate_per_day
        while True:
            yield self.env.timeout(self.rng.exponential(mean_gap))
            self.knock(event.name, displacement(event, self.rng))

    def eclipse_exit_vibration(self, event):
        """The thermal snap as the structure comes out of eclipse."""
        while True:
            yield self.signals["eclipse_end"]
            if self.rng.random() < event.probability:
                self.knock(event.name, displacement(event, self.rng))
