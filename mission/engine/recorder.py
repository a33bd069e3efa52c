"""The recorder: the ledgers the reports read (energy, uptime, pairs in passes) and the timeline.

:class:`Recorder` books every step ``[t, t + dt)`` that the satellite takes: the energy drawn by
the heater and the stage drivers and what the battery could not serve, the time the delivered
pair rate was up (:data:`~mission.metrics.UPTIME_THRESHOLD` of nominal or more) overall and
during passes (the exact time in passes, not whole steps), the pairs coupled into the fibre
while a station sees the satellite, and the time the optimum rested on an end of the stage's
travel. It samples the timeline every ``mission.timeline_step_s`` and keeps the vibration events.
For the secure key (:mod:`mission.reporting.key`) it keeps the pair rate of every step that
overlaps a pass (``pass_rates``: step start [s], pairs into the fibre per second), with or
without a timeline.
"""

from __future__ import annotations

from ..metrics import UPTIME_THRESHOLD
from ..thermal.network import ThermalState
from .orbitdata import OrbitData
from .payload import Payload

__all__ = ["Recorder"]


class Recorder:
    """The run's ledgers and timeline.

    Args:
        orbit: the run's orbit (its passes).
        timeline_step_s: the timeline's sampling interval [s].
        timeline: whether to sample the timeline at all (long sweep tasks do not: it grows with the run).
    """

    def __init__(self, orbit: OrbitData, timeline_step_s: float, timeline: bool = True):
        self.orbit = orbit
        self.timeline_step_s = timeline_step_s
        self.energy = {"alignment_Wh": 0.0, "heater_Wh": 0.0, "deficit_Wh": 0.0}
        self.uptime_s = {"all": 0.0, "pass": 0.0, "pass_total": 0.0}
        self.pairs_in_passes = 0.0
        self.pass_rates: tuple[list[float], list[float]] = ([], [])
        self.travel_held_s = 0.0
        self.vibrations: list[dict] = []
        self.timeline: list[dict] = []
        # the first sample is the initial state, at t = 0; then one per timeline_step_s, at the end of a step
        self.next_sample_s = 0.0 if timeline else float("inf")

    def book_energy(self, dt: float, heater_W: float, deficit_Wh: float, alignment_W: float) -> None:
        """The energy of a step of ``dt``: the heater's, the stage drivers' and the unserved load."""
        energy = self.energy
        energy["heater_Wh"] += heater_W * dt / 3600
        energy["deficit_Wh"] += deficit_Wh
        energy["alignment_Wh"] += alignment_W * dt / 3600

    def book(self, t: float, dt: float, pair_rate_rel: float, detected_rate_hz: float, held: bool) -> None:
        """Book ``[t, t + dt)``: uptime, time held on an end stop, pairs into the fibre during passes.

        Args:
            pair_rate_rel: the delivered pair rate relative to nominal over the step.
            detected_rate_hz: pairs coupled into the fibre per second (source rate x coupling).
            held: whether the optimum rested on an end of the stage's travel.
        """
        ok = pair_rate_rel >= UPTIME_THRESHOLD
        up = self.uptime_s
        if ok:
            up["all"] += dt
        if held:
            self.travel_held_s += dt
        seen = self.orbit.pass_overlap_s(t, t + dt)  # the exact time in passes, not whole steps
        if seen > 0.0:
            up["pass_total"] += seen
            if ok:
                up["pass"] += seen
            self.pairs_in_passes += detected_rate_hz * seen
            self.pass_rates[0].append(t)
            self.pass_rates[1].append(detected_rate_hz)

    def due(self, t: float) -> bool:
        """Whether a timeline sample is due at ``t`` (the end of a step)."""
        return t >= self.next_sample_s

    def sample(self, t: float, sunlit: float, in_pass: bool, thermal: ThermalState, heater_W: float, soc: float, payload: Payload, shock_um, mode: str) -> None:
        """Append a timeline row for the state at ``t`` (the time it holds at) and schedule the next one."""
        _, bright, _, eff = payload.state_now(thermal.bench_C, thermal.oven_C, shock_um)
        dx, dy, dz = payload.bench.optimum_offset_um
        r, th, z = payload.bench.position
        self.timeline.append(
            {
                "time_s": float(t),
                "sunlit_fraction": sunlit,
                "in_pass": in_pass,
                "structure_C": thermal.structure_C,
                "bench_C": thermal.bench_C,
                "oven_C": thermal.oven_C,
                "heater_W": heater_W,
                "state_of_charge": soc,
                "optimum_dx_um": dx,
                "optimum_dy_um": dy,
                "optimum_dz_um": dz,
                "fibre_r_um": r,
                "fibre_theta_rad": th,
                "fibre_z_um": z,
                "coupling_efficiency": eff,
                "brightness_rel": bright,
                "pair_rate_rel": payload.relative_pair_rate(bright, eff),
                "mode": mode,
            }
        )
        self.next_sample_s += self.timeline_step_s

    def vibration(self, t: float, name: str, dxyz) -> None:
        """Record a vibration event: when, which kind, the knock [um]."""
        self.vibrations.append({"time_s": float(t), "event": name, "dx_um": float(dxyz[0]), "dy_um": float(dxyz[1]), "dz_um": float(dxyz[2])})
