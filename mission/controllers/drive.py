"""Drivers that execute a controller's requests against a bench, with or without SimPy.

:class:`Episode` turns one request into its effect on the bench and its duration; the two
drivers differ only in how they let the time pass: :func:`run_trial` adds durations up (the
benchmark: a fixed source), :func:`align_process` waits them out on a SimPy clock (the
mission: the source keeps changing while the controller works). Both apply the same success
rule to every controller: the first measurement whose rate reaches ``task.target_rate_hz``.

A reading that reaches the target with fewer than ``task.success_min_counts`` counts is
*confirmed* by the driver, as a referee: it counts for ``success_min_counts`` counts' worth
of time at the target rate, on the controller's clock, and declares success only if that
count reaches the target too; a position whose confirmation failed is not confirmed again. Without it a controller that gates for milliseconds would be
scored aligned on one lucky reading (a true 85 % passes a 100-count check a third of the
time); with 10 000 counts a true 88 % passes 1.4 % of the time.

The oracle is not run on a fixed bench: :func:`run_trial` reports its lower bound
(:func:`mission.controllers.oracle.alignment_bound`, via a controller's ``bound_trial``
method), the shortest time any controller could need under this rule.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..source.bench import Bench, cartesian, cylindrical
from .base import AlignTask, Controller, Measure, MoveTo, Reading, Request
from .onboard import LocalPeakRule

__all__ = ["Episode", "TrialResult", "run_trial", "align_process", "task_for"]


def task_for(
    bench: Bench,
    cfg,
    max_rate_hz: float | None = None,
    noise_rate_hz: float | None = None,
    controller: Controller | None = None,
    local_peak: LocalPeakRule | None = None,
) -> AlignTask:
    """What a controller may know on ``bench`` now, under the benchmark section ``cfg``.

    Args:
        bench: the bench (its position is the start; its optimum the oracle's truth).
        cfg: a :class:`~mission.controllers.config.BenchmarkConfig` (success rule, time limit).
        max_rate_hz: the on-board estimate of the maximum count rate (default: the bench's true one,
            the paper's benchmark, whose simulator knew it exactly).
        noise_rate_hz: the measured noise rate (default: the bench's true one, likewise).
        controller: the controller the task is for: only one that ``reads_truth`` (the oracle) is
            given where the optimum is; None: the truth is set (the benchmark's oracle bound reads
            the bench itself anyway).
        local_peak: the driver's local-peak rule (None: none).
    """
    truth = bench.optimum_position() if controller is None or controller.reads_truth else None
    return AlignTask(
        max_rate_hz=bench.max_rate_hz if max_rate_hz is None else max_rate_hz,
        noise_rate_hz=float(bench.detector.rate(0.0)) if noise_rate_hz is None else float(noise_rate_hz),
        z0_um=bench.z0_um,
        stage=bench.stage,
        start=bench.position,
        success_fraction=cfg.success_fraction,
        time_limit_s=cfg.time_limit_s,
        success_min_counts=cfg.success_min_counts,
        local_peak=local_peak,
        truth=truth,
    )


@dataclass
class TrialResult:
    """What one alignment attempt did.

    Attributes:
        aligned: a measurement reached the target rate within the time limit.
        time_to_align_s: when that measurement ended [s] (None if not aligned).
        elapsed_s: time used in all [s].
        measurements, moves: request counts.
        measure_s, move_s: time spent counting and moving [s].
        distance_um: stage path length (sum of the slowest-axis travel) [um].
        final_efficiency: the true coupling when the attempt ended.
        extra: what the controller adds to its record (``episode_record()``, e.g. sac_mission's
            ``{"fallback": True, "fallback_step": 20}``); empty for most controllers.
        local_peak: the attempt was accepted at a confirmed local peak (the task's
            :class:`~mission.controllers.onboard.LocalPeakRule`), not at the target.
        confirmed_rate_hz: the rate of the reading (or the referee's confirmation) that ended the
            attempt aligned [1/s]; what the on-board estimate may learn from (None if not aligned).
    """

    aligned: bool = False
    time_to_align_s: float | None = None
    elapsed_s: float = 0.0
    measurements: int = 0
    moves: int = 0
    measure_s: float = 0.0
    move_s: float = 0.0
    final_efficiency: float = 0.0
    trace: list[tuple[float, float, float, float, int]] = field(default_factory=list)
    extra: dict = field(default_factory=dict)
    local_peak: bool = False
    confirmed_rate_hz: float | None = None
    confirmed_counts: int = 0


class Episode:
    """One controller working on one bench, one request at a time.

    Args:
        controller: the controller to run.
        bench: the bench it acts on (its position and source rate may change between steps).
        task: what the controller knows.
        rng: the random stream for counts and for the controller.
        record_trace: keep ``(t, r, theta, z, counts)`` of every measurement.
    """

    def __init__(self, controller: Controller, bench: Bench, task: AlignTask, rng: np.random.Generator, record_trace: bool = False):
        self.controller = controller
        self.bench = bench
        self.task = task
        self.rng = rng
        self.result = TrialResult()
        self.clock_s = 0.0
        self.done = False
        self._record = record_trace
        self._gen: Generator[Request, Any, None] | None = None  # started on the first request, with the task as it is then (see _next)
        self._reply: tuple[float, float, float] | Reading | None = None  # sent back to the controller
        self._refuted_at: tuple[float, float, float] | None = None
        self._pending: MoveTo | Measure | None = None  # fetched by next_gate_s, not yet executed
        # The local-peak rule's state: the best reading (rate, position) and when it last made progress.
        self._best_rate = -1.0
        self._best_at: tuple[float, float, float] | None = None
        self._progress_s = 0.0

    def next_gate_s(self) -> float:
        """How long the controller's next request counts (0 for a move), fetched but not executed [s].

        The mission's scheduler asks it so that a window ends before a count that would overrun
        its budget; the request then opens the next window.
        """
        if self.done:
            return 0.0
        if self._pending is None:
            try:
                self._pending = self._next()
            except StopIteration:
                if self.task.local_peak is None or self._best_at is None:
                    self._finish()
                return 0.0  # (with the local-peak rule, step() still confirms the best point)
        return float(self._pending.integration_s) if isinstance(self._pending, Measure) else 0.0

    def step(self) -> float:
        """Execute the controller's next request; return its duration [s] (0 when done)."""
        if self.done:
            return 0.0
        if self._pending is not None:
            request, self._pending = self._pending, None
        else:
            try:
                request = self._next()
            except StopIteration:
                return self._gave_up()
        res = self.result
        if isinstance(request, MoveTo):
            dt = self.bench.move_to(request.r_um, request.theta_rad, request.z_um)
            self._reply = self.bench.position
            res.moves += 1
            res.move_s += dt
        elif isinstance(request, Measure):
            counts, dt = self.bench.measure(self.rng, request.integration_s, request.min_counts)
            reading = Reading(int(counts), float(dt), self.bench.position)
            self._reply = reading
            res.measurements += 1
            res.measure_s += dt
            if self._record:
                self.trace_point(reading)
            if reading.rate_hz >= self.task.target_rate_hz:
                confirmed, extra = self._confirm(reading)
                if confirmed and self.clock_s + dt + extra <= self.task.time_limit_s:
                    dt += extra
                    self.clock_s += dt
                    res.aligned = True
                    res.time_to_align_s = self.clock_s
                    res.confirmed_rate_hz, res.confirmed_counts = self._confirmed_rate, self._confirmed_counts
                    self._finish()
                    return dt
                dt += extra
            if self.task.local_peak is not None:
                done, extra = self._local_peak(reading, dt)
                dt += extra
                if done:
                    self.clock_s += dt
                    res.aligned = res.local_peak = True
                    res.time_to_align_s = self.clock_s
                    res.confirmed_rate_hz, res.confirmed_counts = self._confirmed_rate, self._confirmed_counts
                    self._finish()
                    return dt
        else:
            raise TypeError(f"controller yielded {request!r}; expected MoveTo or Measure")
        self.clock_s += dt
        if self.clock_s >= self.task.time_limit_s:
            self._finish()
        return dt

    def _next(self) -> Request:
        """The controller's next request (raises StopIteration when it has none).

        The controller starts on the first request, not when the episode is made: in the mission
        the first window may open long after the request, and the controller must see the task
        (the crystal's predicted ``c_max``) of the moment it starts working.
        """
        if self._gen is None:
            self._gen = self.controller.run(self.task, self.rng)
        return self._gen.send(self._reply)

    def _confirm(self, reading: Reading) -> tuple[bool, float]:
        """The referee's confirmation of a short reading: ``(confirmed, time it took)``."""
        need = self.task.success_min_counts
        if reading.counts >= need:
            self._confirmed_rate, self._confirmed_counts = reading.rate_hz, int(reading.counts)
            return True, 0.0
        if reading.position == self._refuted_at:
            return False, 0.0  # one confirmation per position: no fishing with repeated short gates
        gate = need / self.task.target_rate_hz
        counts, dt = self.bench.measure(self.rng, gate)
        self.result.measure_s += dt
        self._confirmed_rate, self._confirmed_counts = counts / dt, int(counts)
        confirmed = counts / dt >= self.task.target_rate_hz
        if not confirmed:
            self._refuted_at = reading.position
        return confirmed, dt

    _confirmed_rate: float | None = None
    _confirmed_counts: int = 0

    def _gave_up(self) -> float:
        """The controller stopped short of the target: under the local-peak rule its best point is confirmed
        (its own "I cannot do better" is the evidence a stall is); returns the time that took [s]."""
        dt = 0.0
        if self.task.local_peak is not None and self._best_at is not None:
            accepted, dt = self._confirm_best(self.clock_s, stay=True)
            self.clock_s += dt
            if accepted:
                self.result.aligned = self.result.local_peak = True
                self.result.time_to_align_s = self.clock_s
                self.result.confirmed_rate_hz, self.result.confirmed_counts = self._confirmed_rate, self._confirmed_counts
        self._finish()
        return dt

    def _local_peak(self, reading: Reading, dt: float) -> tuple[bool, float]:
        """The local-peak rule after a reading that missed the target: ``(accepted, time the referee took)``.

        A reading of at least ``min_counts`` counts that beats the best by ``progress_fraction`` of
        the estimate is progress. After ``stall_s`` of the controller's work without progress the
        referee moves the stage back to the best point, counts ``confirm_counts`` there (their
        worth at the best rate: 0.3 % shot noise at 10^5) and accepts when that count reaches
        ``floor_fraction`` of the estimate; otherwise it returns the stage to where the controller
        left it and the controller goes on (the stall clock restarts).
        """
        rule, task = self.task.local_peak, self.task
        assert rule is not None
        now = self.clock_s + dt
        if reading.counts >= rule.min_counts:
            if reading.rate_hz > self._best_rate + rule.progress_fraction * task.max_rate_hz:
                self._progress_s = now
            if reading.rate_hz > self._best_rate:
                self._best_rate, self._best_at = reading.rate_hz, reading.position
        if self._best_at is None or now - self._progress_s < rule.stall_s:
            return False, 0.0
        self._progress_s = now  # one confirmation per stall
        return self._confirm_best(now)

    def _confirm_best(self, now: float, stay: bool = False) -> tuple[bool, float]:
        """The referee at the best point: ``(accepted, time it took)`` (see :meth:`_local_peak`).

        A *confirmed local peak*: ``confirm_counts`` at the best point reach ``floor_fraction`` of the
        estimate, and none of its ten neighbours (eight at ``lateral_step_um`` around it, 45 deg apart,
        and ``+/- axial_step_um`` along z; ``neighbour_counts`` each) is better by three standard
        deviations of the two rates' Poisson difference. The steps are a quarter of the design
        coupling's 1/e^2 radius and half its Rayleigh range: at the peak every neighbour is ~10 %
        worse; off it, the best neighbour's gain depends on the direction, and is smallest for an
        oblique offset (lateral and axial at once): on leo's bench, over 400 random directions, at
        least 7.4 % at 85 % of the peak, 4.4 % at 90 %, 2.1 % at 93 % (``neighbour_counts`` = 10^5
        resolves 1.3 % at 3 sigma). A rejected point sends the stage back to where the controller
        left it while it works (``stay=False``), or, once it has given up, to its best point
        (``stay=True``: a flight engineer does not leave the fibre where a lost search ended).
        """
        rule, task, res = self.task.local_peak, self.task, self.result
        assert rule is not None and self._best_at is not None
        here = self.bench.position
        spent = 0.0

        def count_at(position, counts_wanted: int) -> tuple[int, float]:
            nonlocal spent
            dt = self.bench.move_to(*position)
            res.moves += 1
            res.move_s += dt
            gate = counts_wanted / max(self._best_rate, 1e-9)
            n, t = self.bench.measure(self.rng, gate)
            res.measurements += 1
            res.measure_s += t
            spent += dt + t
            return int(n), float(t)

        n0, t0 = count_at(self._best_at, max(rule.confirm_counts, rule.min_counts))
        rate = n0 / t0
        accepted = rate >= rule.floor_fraction * task.max_rate_hz
        if accepted and (rule.lateral_step_um > 0 or rule.axial_step_um > 0):
            r, th, z = self._best_at
            x, y = cartesian(r, th)
            s = rule.lateral_step_um
            around = [(s * math.cos(k * math.pi / 4), s * math.sin(k * math.pi / 4), 0.0) for k in range(8)] if s > 0 else []
            if rule.axial_step_um > 0:
                around += [(0.0, 0.0, rule.axial_step_um), (0.0, 0.0, -rule.axial_step_um)]
            for dx, dy, dz in around:
                nr, nth = cylindrical(x + dx, y + dy)
                n1, t1 = count_at((nr, nth, z + dz), rule.neighbour_counts)
                # W = (r1 - r0) / sqrt(r1 / t1 + r0 / t0): Poisson rates' difference in standard deviations.
                r1 = n1 / t1
                if (r1 - rate) / math.sqrt(max(r1 / t1 + rate / t0, 1e-12)) > 3.0:
                    accepted = False
                    break
        if accepted and now + spent <= task.time_limit_s:
            dt = self.bench.move_to(*self._best_at)  # back onto the peak
            res.moves += 1
            res.move_s += dt
            self._confirmed_rate, self._confirmed_counts = rate, n0
            return True, spent + dt
        self._best_rate = rate  # the confirmed value replaces the (noise-selected) best reading
        back = self.bench.move_to(*(self._best_at if stay else here))
        res.moves += 1
        res.move_s += back
        return False, spent + back

    def controller_record(self) -> dict:
        """The controller's own fields of this attempt's record (its ``episode_record()``, if it has one)."""
        hook = getattr(self.controller, "episode_record", None)
        if hook is None or self._gen is None:  # (not started: the controller's fields are another attempt's)
            return {}
        return dict(hook())

    def trace_point(self, reading: Reading) -> None:
        r, th, z = reading.position
        self.result.trace.append((self.clock_s + reading.elapsed_s, r, th, z, reading.counts))

    def _finish(self) -> None:
        self.done = True
        self.result.elapsed_s = min(self.clock_s, self.task.time_limit_s)
        self.result.final_efficiency = self.bench.efficiency()
        self.result.extra = self.controller_record()
        if self._gen is not None:
            self._gen.close()


def run_trial(controller: Controller, bench: Bench, task: AlignTask, rng: np.random.Generator, record_trace: bool = False) -> TrialResult:
    """Run a controller on a fixed bench until aligned or out of time (the benchmark).

    A controller with a ``bound_trial(bench, task)`` method (the oracle) is not run: its
    result is that bound, which needs no random numbers.
    """
    bound = getattr(controller, "bound_trial", None)
    if bound is not None and bench.world is None:  # (the bound's closed form is the Gaussian bench's: on the world's, the oracle runs)
        return bound(bench, task)
    episode = Episode(controller, bench, task, rng, record_trace)
    while not episode.done:
        episode.step()
    return episode.result


def align_process(env, controller: Controller, bench: Bench, task: AlignTask, rng: np.random.Generator, before_step=None):
    """A SimPy process running a controller while the rest of the mission goes on.

    Args:
        env: the ``simpy.Environment``.
        before_step: optional callable run before each request (e.g. to refresh the bench's
            source rate and misalignment from the mission state at ``env.now``).

    Returns (as the process value): the :class:`TrialResult`.
    """
    episode = Episode(controller, bench, task, rng)
    while not episode.done:
        if before_step is not None:
            before_step()
        dt = episode.step()
        if dt > 0:
            yield env.timeout(dt)
    return episode.result
