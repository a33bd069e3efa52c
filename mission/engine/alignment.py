"""Monitoring and recalibration as SimPy processes.

The monitor counts for a short gate every ``monitor.interval_s`` and compares the rate with
the on-board estimate of the rate at perfect alignment (:class:`~mission.controllers.onboard.OnboardEstimate`:
a ground calibration scaled by the last confirmed peak; never the simulator's truth); after ``confirmations`` low
counts in a row it asks for a recalibration (both triggers are :class:`~mission.engine.monitor.Monitor`'s
processes). The scheduler grants a window only within the
budgets (state of charge, window length, alignment time per orbit, no alignment during or
just before a ground pass) and closes it early if the charge falls to the floor; inside the window the controller runs as a SimPy process
(:class:`mission.controllers.drive.Episode`, one request at a time) while the orbit,
temperature and drift go on. A window that runs out pauses the episode; the next window
resumes it from where it stopped.

With ``schedule.prepass_check``, a third process counts once ``prepass_lead_s`` before each
ground pass (each stretch of passes, overlapping ones merged) and, if the rate is below
``prepass_fraction`` of the prediction, asks for a recalibration at once: its windows obey
the same budgets (they end ``pass_guard_s`` before the pass), so the source is at its peak
when the key is made. The count draws from its own stream (``prepass``).

What the controller is told (:meth:`Recalibrator._task`) is the satellite's knowledge only: the
estimate, the noise rate a shutter count measured at the request, Z0, the stage; the true
optimum is given to a controller that ``reads_truth`` (the oracle) alone. Every episode runs
under the same local-peak rule (``onboard.local_peak_*``), and its outcome updates the estimate
(:meth:`~mission.controllers.onboard.OnboardEstimate.confirm`; recorded per recalibration).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..controllers.base import AlignTask
from ..controllers.drive import Episode, task_for
from ..controllers.onboard import LocalPeakRule, OnboardEstimate
from ..streams import stream
from .monitor import Monitor
from .satellite import Satellite

#: The named random stream of the shutter's dark counts (the on-board noise measurement).
SHUTTER = "shutter"

__all__ = ["Recalibrator"]


class Recalibrator:
    """The monitor and the scheduler of one satellite, running one controller.

    Args:
        sat: the satellite.
        controller: the alignment controller.
        rng: the random stream of the alignment counts (the controller's episodes).
        monitor_rng: the random stream of the monitor's counts (default: ``rng``).
        prepass_rng: the random stream of the pre-pass counts (default: ``monitor_rng``).
    """

    def __init__(
        self,
        sat: Satellite,
        controller,
        rng: np.random.Generator,
        monitor_rng: np.random.Generator | None = None,
        prepass_rng: np.random.Generator | None = None,
    ):
        self.sat = sat
        self.env = sat.env
        self.controller = controller
        self.rng = rng
        monitor_rng = rng if monitor_rng is None else monitor_rng
        self.sched = sat.scenario.schedule
        self.records: list[dict] = []
        self.used_by_orbit: dict[int, float] = {}
        self._open: dict | None = None
        # The flight software's knowledge: the estimate starts at (1 + bias) x the true aligned rate.
        ob = sat.scenario.onboard
        self.onboard_cfg = ob
        crystal, shift = sat.model.crystal, ob.calibration_temperature_error_C
        self.shutter_rng = stream(sat.seed, SHUTTER)
        self.onboard = OnboardEstimate.start(
            ob,
            lambda t: crystal.brightness_rel_scalar(t - shift),
            sat.model.detector.dead_time_s,
            sat.true_max_rate_hz(),
            sat.thermal.state.oven_C,
            self._shutter_counts(),
            ob.noise_gate_s,
        )
        self.local_peak = LocalPeakRule.for_source(ob, sat.model.coupling)  # the design's optics: known on board
        self.triggers = Monitor(sat, self.predicted_max_rate_hz, monitor_rng, monitor_rng if prepass_rng is None else prepass_rng)
        self.env.process(self.triggers.monitor())
        self.env.process(self.scheduler())
        if self.sched.prepass_check:
            self.env.process(self.triggers.prepass())

    def _shutter_counts(self) -> int:
        """Dark + background counts of one shutter gate (the detector sees no signal; the truth is only the world's)."""
        return int(self.shutter_rng.poisson(float(self.sat.bench.detector.rate(0.0)) * self.onboard_cfg.noise_gate_s))

    def predicted_max_rate_hz(self) -> float:
        """The on-board estimate of the count rate at perfect alignment, at the crystal temperature the oven reads [1/s]."""
        return self.onboard.max_rate_hz(self.sat.thermal.state.oven_C)

    def orbit_number(self, t_s: float | None = None) -> int:
        return int((self.env.now if t_s is None else t_s) // self.sat.orbit.period_s)

    # --- the scheduler ------------------------------------------------------------------

    def window_allowed_s(self) -> float:
        """How long a window may run if it started now [s] (0: not now)."""
        sat, s, now = self.sat, self.sched, self.env.now
        sat.sync()
        if sat.power.battery.soc < sat.power.min_soc:
            return 0.0
        in_pass = sat.in_pass
        if in_pass and not s.align_during_passes:
            return 0.0
        budget = s.max_alignment_s_per_orbit - self.used_by_orbit.get(self.orbit_number(), 0.0)
        length = min(s.max_window_s, budget, sat.duration_s - now)
        if not s.align_during_passes:
            length = min(length, sat.orbit.next_pass_start(now) - now - s.pass_guard_s)
        return max(0.0, length)

    def scheduler(self):
        """Wait for a request; run the controller in windows until aligned or out of time."""
        while True:
            trigger = yield self.triggers.requested
            yield from self.recalibrate(trigger)

    def _task(self) -> AlignTask:
        """What the controller may know now; the mission's own success rule (``schedule.alignment_target``)."""
        sc = self.sat.scenario
        rule = dataclasses.replace(sc.benchmark, success_fraction=sc.schedule.alignment_target)
        return task_for(self.sat.bench, rule, self.predicted_max_rate_hz(), self.onboard.noise_rate_hz, controller=self.controller, local_peak=self.local_peak)

    def recalibrate(self, trigger: str):
        """One recalibration: possibly several windows, one controller episode."""
        sat = self.sat
        power_W = sat.scenario.power.alignment_power_W
        sat.sync()
        self.onboard.measure_noise(self._shutter_counts(), self.onboard_cfg.noise_gate_s)  # while it waits for a window
        estimate_hz = self.predicted_max_rate_hz()
        episode = Episode(self.controller, sat.bench, self._task(), self.rng)
        self._open = rec = _opening(sat, self.controller.name, self.orbit_number(), trigger, episode, estimate_hz, self.onboard.noise_rate_hz)
        while not episode.done and self.env.now < sat.duration_s:
            allowed = self.window_allowed_s()
            if allowed <= 0:
                sat.mode = "waiting"
                yield self.env.timeout(min(self.sched.retry_s, max(sat.duration_s - self.env.now, 1e-6)))
                continue
            rec["windows"] += 1
            sat.mode = "aligning"  # (takes the steps up to now: the task below reads the bench as it is)
            # Where the optimum is now: the oracle's truth, and no other controller's; c_max is updated
            # before each step below.
            if getattr(self.controller, "reads_truth", False):
                episode.task = dataclasses.replace(episode.task, truth=sat.bench.optimum_position())
            t_open = float(self.env.now)
            orbit = self.orbit_number()
            # The window closes early if the charge falls to the floor while it runs.
            while not episode.done and self.env.now - t_open < allowed:
                sat.sync()
                if not sat.power.battery.soc >= sat.power.min_soc:
                    break
                # A count that would overrun the window waits for the next one (unless it is this window's
                # first request: a window always makes progress, even when one count exceeds it).
                if self.env.now > t_open and self.env.now - t_open + episode.next_gate_s() > allowed:
                    break
                # The crystal moves between windows and within one: the success rule (and a controller's
                # first task) follows it.
                rate = self.predicted_max_rate_hz()
                if rate != episode.task.max_rate_hz:
                    episode.task = dataclasses.replace(episode.task, max_rate_hz=rate)
                dt = episode.step()  # on the bench as it is now (synced just above)
                if dt > 0:
                    sat.add_alignment_s(dt)  # charged to the battery at the next steps
                    rec["energy_Wh"] += power_W * dt / 3600
                    self.used_by_orbit[orbit] = self.used_by_orbit.get(orbit, 0.0) + dt
                    yield self.env.timeout(dt)
            sat.mode = "waiting" if not episode.done else "nominal"
        sat.mode = "nominal"
        self.close()

    def close(self) -> None:
        """Record the recalibration under way (at the end of the run: unfinished, not aligned)."""
        rec, self._open = self._open, None
        if rec is None:
            return
        episode = rec.pop("episode")
        res = episode.result
        self.sat.sync()
        oven_C = self.sat.thermal.state.oven_C
        update = ""
        if res.aligned and res.confirmed_rate_hz is not None:
            update = self.onboard.confirm(res.confirmed_rate_hz, oven_C, res.local_peak, res.confirmed_counts)
        self.records.append(_closing(rec, episode, self.sat, update, self.onboard.max_rate_hz(oven_C)))


def _opening(sat: Satellite, controller: str, orbit: int, trigger: str, episode: Episode, estimate_hz: float, noise_estimate_hz: float) -> dict:
    """What a recalibration records when it is asked for (its episode, popped on closing, included)."""
    return {
        "controller": controller,
        "orbit": orbit,
        "start_s": float(sat.env.now),
        "trigger": trigger,
        "windows": 0,
        "energy_Wh": 0.0,
        "episode": episode,
        "start_efficiency": sat.bench.efficiency(),
        "start_oven_C": sat.thermal.state.oven_C,
        "start_soc": sat.power.battery.soc,
        "start_offset_um": float(np.hypot(*sat.bench.optimum_offset_um[:2])),
        "estimate_hz": estimate_hz,
        "noise_estimate_hz": noise_estimate_hz,
    }


def _closing(rec: dict, episode: Episode, sat: Satellite, update: str, estimate_after_hz: float) -> dict:
    """The recalibration's row: its opening record, the episode's result and the estimate's update."""
    res = episode.result
    return {
        **{k: rec[k] for k in ("controller", "orbit", "start_s")},
        "end_s": float(sat.env.now),
        "trigger": rec["trigger"],
        "aligned": bool(res.aligned),
        "time_to_align_s": res.time_to_align_s if res.aligned else np.nan,
        "working_s": episode.clock_s,
        "windows": rec["windows"],
        "energy_Wh": rec["energy_Wh"],
        "moves": res.moves,
        "measurements": res.measurements,
        "final_efficiency": sat.bench.efficiency(),
        **{k: rec[k] for k in ("start_efficiency", "start_oven_C", "start_soc", "start_offset_um")},
        # The on-board knowledge and the local-peak rule (issue 22); true_max_rate_hz is the world's,
        # recorded for the reader, read by nothing on board.
        "local_peak": bool(res.local_peak),
        "estimate_update": update,
        "estimate_hz": rec["estimate_hz"],
        "estimate_after_hz": estimate_after_hz,
        "true_max_rate_hz": sat.true_max_rate_hz(),
        "noise_estimate_hz": rec["noise_estimate_hz"],
        **episode.controller_record(),  # e.g. sac_mission's "fallback"
    }
