"""The satellite as SimPy processes: orbit events, thermal and power, disturbances.

:class:`Satellite` owns the physical state (thermal network, battery, bench) and its
processes, started when it is built: ``environment`` steps the pure models every
``step_s``, ``orbit_events`` turns eclipse and pass crossings into SimPy events that other
processes can wait on, and one process per vibration kind knocks the fibre.
"""

from __future__ import annotations

import numpy as np
import simpy

from ..disturbances import Mount, clamp_to_travel, displacement, eclipse_exit_knock, poisson_gap_s
from ..power import Battery, load_W, node_dissipation_W, solar_power_W
from ..source.model import SourceModel
from ..streams import CREEP, event_stream, stream
from ..thermal.loads import EnvironmentLoads
from ..thermal.network import ThermalNetwork, fibre_offset_um
from .orbitdata import OrbitData

__all__ = ["Satellite", "MODES"]

MODES = ("nominal", "aligning", "waiting")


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
    """

    def __init__(self, env: simpy.Environment, scenario, orbit: OrbitData, model: SourceModel,
                 seed: int, duration_s: float, timeline: bool = True):
        self.env = env
        self.scenario = scenario
        self.orbit = orbit
        self.model = model
        self.seed = seed
        self.duration_s = duration_s
        self.step_s = scenario.mission.step_s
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
        self.brightness = float(model.crystal.brightness_rel(self.thermal.state.oven_C))  # refreshed each step
        self.mode = "nominal"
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
        self.signals = {k: env.event() for k in ("eclipse_start", "eclipse_end", "pass_start", "pass_end")}
        self._refresh_bench()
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

    def relative_pair_rate(self) -> float:
        """Pairs delivered into the fibre relative to nominal (set point, perfect alignment)."""
        return self.brightness / self.nominal_brightness * self.bench.efficiency() / self.model.coupling.peak_efficiency

    def predicted_max_rate_hz(self) -> float:
        """The count rate at perfect alignment for the crystal temperature the oven reads [1/s]."""
        return self.bench.max_rate_hz

    def _refresh_bench(self) -> None:
        th = self.scenario.thermal.bench
        drift = np.array(fibre_offset_um(self.thermal.state.bench_C, th.reference_C, th.expansion_um_per_K), dtype=float)
        # The stage's travel is enforced: the optimum cannot leave what the stage reaches (end stops).
        offset, self._held = clamp_to_travel(drift + self.shock_um, self.bench.z0_um, self.bench.stage)
        self.bench.optimum_offset_um = tuple(float(v) for v in offset)
        self.brightness = float(self.model.crystal.brightness_rel(self.thermal.state.oven_C))
        self.bench.source_rate_hz = float(self.model.photon_rate_for_brightness(self.brightness))

    # --- processes ----------------------------------------------------------------------

    def environment(self):
        """Step sunlight, thermal, power and the bench every ``step_s``; sample the timeline."""
        cfg_p = self.scenario.power
        while self.env.now < self.duration_s:
            dt = min(self.step_s, self.duration_s - self.env.now)  # the last step ends with the run
            i = self.orbit.index(self.env.now)
            self.sunlit = float(self.orbit.sunlit_fraction[i])
            # Load shedding: below this charge the power system denies the oven heater.
            self.heater_shed = self.battery.soc <= cfg_p.heater_shed_soc
            # Alignment ran for pending_alignment_s of the last step: its average power heats the bench now.
            align_W = cfg_p.alignment_power_W * min(self.pending_alignment_s, dt) / dt
            self.pending_alignment_s = max(0.0, self.pending_alignment_s - dt)
            structure_W, bench_W = self.dissipation_W(align_W)
            owed_J, self.heat_owed_J = self.heat_owed_J, 0.0
            self.thermal.step(dt, absorbed_W=self.loads.absorbed_W(self.env.now), structure_W=structure_W + owed_J / dt,
                              bench_W=bench_W, available_W=0.0 if self.heater_shed else None)
            self.heater_W = self.thermal.heater_W
            generation = float(solar_power_W(self.sunlit, cfg_p))
            led = self.battery.ledger
            losses0 = led.charge_loss_Wh + led.discharge_loss_Wh
            _, deficit = self.battery.step(dt, generation, load_W(cfg_p, self.heater_W, True, False) + align_W)
            self.heat_owed_J = (led.charge_loss_Wh + led.discharge_loss_Wh - losses0 - deficit) * 3600.0
            self.energy["heater_Wh"] += self.heater_W * dt / 3600
            self.energy["deficit_Wh"] += deficit
            self.energy["alignment_Wh"] += align_W * dt / 3600
            self.min_soc_seen = min(self.min_soc_seen, self.battery.soc)
            self.shock_um = self.mount.offset_at(self.env.now + dt)
            self._refresh_bench()
            self._account(dt)
            if self.env.now >= self._next_sample_s:
                self._sample()
                self._next_sample_s += self.scenario.mission.timeline_step_s
            yield self.env.timeout(dt)

    def dissipation_W(self, alignment_W: float = 0.0) -> tuple[float, float]:
        """Electrical heat of the loads other than the heater: ``(structure_W, bench_W)`` [W].

        Args:
            alignment_W: the stage drivers' mean power over the interval [W] (on the bench).
        """
        return node_dissipation_W(self.scenario.power, self.scenario.thermal.bench.dissipation_W, alignment_W)

    def flush(self) -> None:
        """At the end of a run: book the alignment energy spent since the last step."""
        self.energy["alignment_Wh"] += self.scenario.power.alignment_power_W * self.pending_alignment_s / 3600
        self.pending_alignment_s = 0.0

    def _account(self, dt: float) -> None:
        rel = self.relative_pair_rate()
        ok = rel >= 0.9
        self.uptime_s["all"] += dt if ok else 0.0
        self.travel_held_s += dt if self._held else 0.0
        if self.in_pass:
            self.uptime_s["pass_total"] += dt
            self.uptime_s["pass"] += dt if ok else 0.0
            self.pairs_in_passes += self.bench.source_rate_hz * self.bench.efficiency() * dt

    def _sample(self) -> None:
        s = self.thermal.state
        dx, dy, dz = self.bench.optimum_offset_um
        r, th, z = self.bench.position
        self.timeline.append({
            "time_s": float(self.env.now), "sunlit_fraction": self.sunlit, "in_pass": self.in_pass,
            "structure_C": s.structure_C, "bench_C": s.bench_C, "oven_C": s.oven_C, "heater_W": self.heater_W,
            "state_of_charge": self.battery.soc, "optimum_dx_um": dx, "optimum_dy_um": dy, "optimum_dz_um": dz,
            "fibre_r_um": r, "fibre_theta_rad": th, "fibre_z_um": z, "coupling_efficiency": self.bench.efficiency(),
            "brightness_rel": self.brightness,
            "pair_rate_rel": self.relative_pair_rate(), "mode": self.mode,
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
