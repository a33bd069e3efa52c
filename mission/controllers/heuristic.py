"""The heuristic alignment algorithm (HA) of the paper (Methods; Supplementary Note 2).

The HA mimics a manual laboratory alignment of the input fibre:

1. **Blind jump** to the nominal optimum ``Z0`` along z (x, y stay where they are).
2. **Verification**: one gate of up to 120 s at ``Z0``; unless the counts exceed the
   background expected from ``task.noise_rate_hz`` by ``verify_sigma`` standard deviations
   the fibre is "misaligned beyond automated recovery" and the HA aborts: it stops (Note 2's
   text: "the algorithm is terminated") or starts over (the flowchart's caption: "aborted and
   restarted"), as ``on_abort`` says.
3. **Alternating searches**: an axial line search along z, then a radial search with a
   four-point square around the current point, and again, each probe judged against the last
   good point with the standardized statistic ``W`` (:func:`w_statistic`) at a one-sided
   normal threshold (99.5 % axial, 99.9 % radial) plus the minimum-count conditions. Each
   judgement has three outcomes, and they take different branches:

   * **better** (W above the threshold *and* the counts above the "better" floor): accept
     the probe as the new good point; go on the same way with the same step.
   * **worse** (W below minus the threshold *and*, axially, the counts above the "worse"
     floor): a significant loss. A first worse axial step is an overshoot: reverse and
     shrink the step to 2/3; a radial square whose best probe is worse holds the peak
     inside it: shrink it to 2/3. The ``worse_to_back``-th (2 or 3) consecutive worse
     result sends the fibre back to the last good point and ends that axis' search.
   * **inconclusive** (|W| below the threshold, or a significant W on too few counts): an
     axial probe first gathers more counts at the same place (the gate doubles, up to its
     time limit ``axial_gate_s``) and is judged again; still inconclusive, the step is kept
     (no reversal, no shrink) and the search turns to the other axis (Note 2: "terminate the
     current axis search in favour of exploring another"). Note 2 gives the radial search
     no "worse" rule: a square without a better probe shrinks, inconclusive or not (kept at
     its size it would only repeat itself; when its probes straddle the peak, only a
     smaller square gets closer). Such squares are logged as ``inconclusive_radial``.

   An axial step that would leave the stage's travel turns back before it is taken (a
   step clipped at the limit would only re-measure the good point, inconclusively).

   Several cycles (axial + radial) without a significant improvement re-initialise the
   search at ``Z0`` with the initial steps. Note 2's "decision tree that analyzes up to four
   previous measurements ... based on consecutive failures" needs no more memory than this:
   the last good point and one streak counter of consecutive failures (worse axial steps,
   squares without a better probe; at most ``worse_to_back`` <= 3 of them, plus the good
   point: four measurements), so it is implemented as that streak counter.
4. It never stops by itself after a successful verification: the driver ends it at 90 % of
   the theoretical maximum rate or at the time limit (3600 s).

Each axial or radial measurement counts for at least its minimum gate (default 31 s, the
paper's t_step; the Methods' "minimum time constraints"), then on until its minimum counts
or its time limit. The count floors and time limits bind only where the detector sees few
counts (a dim source on a dark detector: under ~80 counts/s in all at the defaults); a high
background dilutes the signal's share of the rate, so that W needs the longer gates an
inconclusive axial probe asks for. How each ambiguity of Note 2 was read:
``design/heuristic.md``.

The decision state is explicit (:class:`HAState`, ``controller.state``) and every branch
taken is appended to ``controller.events`` (e.g. ``("overshoot", 266.7)``), so tests and
debugging can see which branch of Note 2 fired.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..source.bench import cartesian, cylindrical
from .base import AlignTask, Controller, Measure, MoveTo
from .config import HAConfig

__all__ = ["HAConfig", "HAState", "Sample", "HeuristicController", "w_statistic"]


def w_statistic(n: float, s: float, n_prev: float, s_prev: float, pseudo_count: float = 0.5) -> float:
    """The paper's standardized log rate ratio between a new and the previous position.

    ``W = [ln(N/N_prev) - ln(S/S_prev)] / sqrt(1/N_prev + 1/N)`` (Supplementary Note 2):
    the log of the ratio of the two measured rates over its Poisson standard error, so that
    ``W ~ N(0, 1)`` when the rates are equal and the counts are large. ``pseudo_count`` is
    added to both counts so that zero counts give a finite W (0.5 is the Haldane-Anscombe
    correction of a log ratio of counts; 0 reproduces the printed formula exactly).

    Args:
        n, s: counts and gate length at the new position [-, s].
        n_prev, s_prev: the same at the previous position [-, s].
        pseudo_count: added to ``n`` and ``n_prev``.
    """
    a, b = n + pseudo_count, n_prev + pseudo_count
    if a <= 0 or b <= 0 or s <= 0 or s_prev <= 0:
        raise ValueError(f"W needs positive counts and gates; got N={n}, N_prev={n_prev}, S={s}, S_prev={s_prev}")
    return (math.log(a / b) - math.log(s / s_prev)) / math.sqrt(1.0 / b + 1.0 / a)


@dataclass(frozen=True)
class Sample:
    """One measurement at a Cartesian position ``(x, y, z)`` [um]: ``counts`` over ``elapsed_s``."""

    x_um: float
    y_um: float
    z_um: float
    counts: int
    elapsed_s: float

    @property
    def xyz(self) -> tuple[float, float, float]:
        return self.x_um, self.y_um, self.z_um

    @property
    def rate_hz(self) -> float:
        return self.counts / self.elapsed_s if self.elapsed_s > 0 else 0.0


@dataclass
class HAState:
    """The HA's decision state, kept explicit so that tests can read which branch fired.

    Attributes:
        phase: "jump", "verify", "axial", "radial" or "stopped".
        good: the last good point and its measurement (every W is taken against it).
        axial_step_um, radial_step_um: the current steps [um].
        axial_dir: +1 or -1, the direction of the next axial step.
        streak: consecutive failures in the current search: significantly worse axial steps,
            radial squares without a better probe (Note 2's decision tree over the last
            measurements reduces to this one counter).
        failed_cycles: consecutive axial+radial cycles without an accepted improvement.
        cycles, reinits: counters.
    """

    phase: str = "jump"
    good: Sample | None = None
    axial_step_um: float = 0.0
    radial_step_um: float = 0.0
    axial_dir: int = 1
    streak: int = 0
    failed_cycles: int = 0
    cycles: int = 0
    reinits: int = 0


class HeuristicController(Controller):
    """The paper's heuristic alignment algorithm, as a sans-IO controller (see the module doc).

    Args:
        config: the settings (defaults: :class:`HAConfig`).

    One instance runs one trial at a time: :meth:`run` resets ``state`` and ``events``.

    Attributes:
        state: the decision state of the current (or last) run.
        events: the branches taken, in order, as tuples ``(kind, *details)``: ``("jump", z)``,
            ``("verify", passed, counts, elapsed_s)``, ``("abort",)``, ``("restart",)``,
            ``("accept_axial", z)``, ``("overshoot", new_step)``,
            ``("more_counts", z, counts, elapsed_s)`` (an inconclusive axial look counted on),
            ``("inconclusive_axial", z, why)`` and ``("inconclusive_radial", x, y, why)`` (``why``:
            ``"w"``, W not significant, or ``"counts"``, significant on too few counts),
            ``("accept_radial", x, y)``, ``("radial_shrink", new_step)``,
            ``("travel_limit", z)`` (an axial step that would leave the stage's travel turns back),
            ``("back_to_good", (x, y, z))``, ``("cycle_failed", n)``, ``("reinit",)``.
    """

    name = "ha"

    def __init__(self, config: HAConfig | None = None):
        self.config = config if config is not None else HAConfig()
        self.state = HAState()
        self.events: list[tuple] = []
        self._z_travel = (-math.inf, math.inf)

    # --- the requests, wrapped so that the HA thinks in Cartesian (x, y, z) -------------------
    def _move(self, x: float, y: float, z: float) -> Generator[MoveTo, Any, tuple[float, float, float]]:
        r, th = cylindrical(x, y)
        reached = yield MoveTo(r, th, z)
        if reached is None:  # a bare driver that does not reply: assume the move happened
            return x, y, z
        rx, ry = cartesian(reached[0], reached[1])
        return float(rx), float(ry), float(reached[2])  # after the stage's travel-limit clipping

    def _count(self, pos: tuple[float, float, float], gate_s: float, min_counts: int, min_gate_s: float = 0.0):
        """Count for at least ``min_gate_s``, then on until ``min_counts`` or ``gate_s`` in all.

        Two requests when there is a minimum gate: a fixed one, then a count-until for the rest.
        """
        n, t = 0, 0.0
        if min_gate_s > 0:
            first = yield Measure(min(min_gate_s, gate_s))
            n, t = int(first.counts), float(first.elapsed_s)
        if n < min_counts and t < gate_s:
            more = yield Measure(gate_s - t, min_counts - n)
            n, t = n + int(more.counts), t + float(more.elapsed_s)
        return Sample(*pos, n, t)

    def _gates(self, kind: str) -> tuple[float, int, float]:
        """``(time limit, counts that end the gate, minimum time)`` of an axial or radial measurement."""
        c = self.config
        if kind == "axial":
            return c.axial_gate_s, c.axial_better_min_counts, c.axial_min_gate_s
        return c.radial_gate_s, c.radial_min_counts, c.radial_min_gate_s

    def _probe(self, x, y, z, kind: str):
        pos = yield from self._move(x, y, z)
        return (yield from self._count(pos, *self._gates(kind)))

    def _judge(self, new: Sample, ref: Sample, z_thr: float, better_min: int, worse_min: int) -> tuple[str, str]:
        """``(verdict, why)``: 'better', 'worse' or 'inconclusive', from W, the threshold and the count floors.

        ``why`` says what an inconclusive verdict lacked: ``"w"`` (|W| below the threshold) or
        ``"counts"`` (W significant, but the new measurement is below its count floor).
        """
        w = w_statistic(new.counts, new.elapsed_s, ref.counts, ref.elapsed_s, self.config.pseudo_count)
        if w > z_thr:
            return ("better", "") if new.counts >= better_min else ("inconclusive", "counts")
        if w < -z_thr:
            return ("worse", "") if new.counts >= worse_min else ("inconclusive", "counts")
        return "inconclusive", "w"

    def _axial_probe(self, z: float):
        """Probe ``z`` at the good point's (x, y); count on while W is inconclusive and time is left.

        Returns ``(sample, verdict, why)``. The first look is the usual gate (minimum time, then
        on to ``axial_better_min_counts`` or the time limit); an inconclusive look doubles the
        gate, up to ``axial_gate_s`` in all, and is judged again on all its counts. (Judging
        after each look is a sequential test: with two looks, the default, its false-alarm
        rate is at most twice the nominal 0.5 %.)
        """
        cfg, g = self.config, self.state.good
        assert g is not None  # set by run() before any search
        pos = yield from self._move(g.x_um, g.y_um, z)
        new = yield from self._count(pos, *self._gates("axial"))
        floors = (cfg.axial_better_min_counts, cfg.axial_worse_min_counts)
        verdict, why = self._judge(new, g, cfg.z_axial, *floors)
        while verdict == "inconclusive" and new.elapsed_s < cfg.axial_gate_s:
            more = yield Measure(min(max(new.elapsed_s, 1.0), cfg.axial_gate_s - new.elapsed_s))
            new = Sample(*pos, new.counts + int(more.counts), new.elapsed_s + float(more.elapsed_s))
            self.events.append(("more_counts", new.z_um, new.counts, new.elapsed_s))
            verdict, why = self._judge(new, g, cfg.z_axial, *floors)
        return new, verdict, why

    # --- the algorithm --------------------------------------------------------------------------
    def run(self, task: AlignTask, rng: np.random.Generator):
        cfg, st = self.config, HAState()
        self.state, self.events, self._z_travel = st, [], (task.stage.z_min_um, task.stage.z_max_um)
        x0, y0 = cartesian(task.start[0], task.start[1])
        while True:
            st.phase = "jump"
            pos = yield from self._move(float(x0), float(y0), task.z0_um)
            self.events.append(("jump", pos[2]))
            st.phase = "verify"
            ok, sample = yield from self._verify(task, pos)
            if ok:
                break
            self.events.append(("abort",))
            if cfg.on_abort == "stop":
                st.phase = "stopped"
                return
            self.events.append(("restart",))  # the flowchart: Abort -> Start
        st.good = sample
        self._reset_steps(st)
        while True:
            st.cycles += 1
            improved = yield from self._axial(st)
            improved |= yield from self._radial(st)
            if improved:
                st.failed_cycles = 0
                continue
            st.failed_cycles += 1
            self.events.append(("cycle_failed", st.failed_cycles))
            if st.failed_cycles >= cfg.failed_cycles_to_reinit:
                yield from self._reinit(st, task)

    def _reset_steps(self, st: HAState) -> None:
        st.axial_step_um, st.radial_step_um, st.axial_dir = self.config.axial_step_um, self.config.radial_step_um, 1

    def _verify(self, task: AlignTask, pos):
        """The verification gate at Z0: are the counts above the expected background?"""
        cfg = self.config
        # Early stop only once the counts are far above what background alone gives in a full
        # gate, so a background-only gate always runs its whole length ("maximum sensitivity").
        stop = max(cfg.verify_stop_counts, math.ceil(2 * task.noise_rate_hz * cfg.verify_gate_s) + 1)
        sample = yield from self._count(pos, cfg.verify_gate_s, stop)
        background = task.noise_rate_hz * sample.elapsed_s
        # max(., 1): with no dark counts at all, any count is signal, but one is not proof.
        ok = sample.counts - background > cfg.verify_sigma * math.sqrt(max(background, 1.0))
        self.events.append(("verify", bool(ok), sample.counts, sample.elapsed_s))
        return ok, sample

    def _axial(self, st: HAState):
        """Line search along z from the last good point; True if an improvement was accepted."""
        cfg, st.phase, st.streak = self.config, "axial", 0
        improved = False
        while True:
            g = st.good
            assert g is not None  # set by run() before any search
            z_lo, z_hi = self._z_travel
            if not z_lo <= g.z_um + st.axial_dir * st.axial_step_um <= z_hi:
                # The step would run into the stage's travel limit: turn (no measurement needed).
                st.axial_dir = -st.axial_dir
                self.events.append(("travel_limit", g.z_um))
                if not z_lo <= g.z_um + st.axial_dir * st.axial_step_um <= z_hi:
                    return improved  # a step longer than the travel either way: nothing to probe
            new, verdict, why = yield from self._axial_probe(g.z_um + st.axial_dir * st.axial_step_um)
            if verdict == "better":
                st.good, st.streak, improved = new, 0, True
                self.events.append(("accept_axial", new.z_um))
                continue  # keep going the same way with the same step
            if verdict == "inconclusive":
                # No significant difference even with more counts: keep the step and the
                # direction, and explore the other axis (the radial search starts from g).
                self.events.append(("inconclusive_axial", new.z_um, why))
                return improved
            st.streak += 1
            if st.streak >= cfg.worse_to_back:
                yield from self._back_to_good(st)
                return improved
            # A significant loss: an overshoot. The peak is behind us, so look on the other
            # side of the good point with a finer step.
            st.axial_dir = -st.axial_dir
            st.axial_step_um = max(st.axial_step_um * cfg.shrink_factor, cfg.axial_min_step_um)
            self.events.append(("overshoot", st.axial_step_um))

    def _radial(self, st: HAState):
        """Four-point squares around the last good point; True if an improvement was accepted."""
        cfg, st.phase, st.streak = self.config, "radial", 0
        improved = False
        while True:
            g, s = st.good, st.radial_step_um
            assert g is not None  # set by run() before any search
            probes = []
            for dx, dy in ((s, 0.0), (0.0, s), (-s, 0.0), (0.0, -s)):  # one knob at a time, as by hand
                probes.append((yield from self._probe(g.x_um + dx, g.y_um + dy, g.z_um, "radial")))
            best = max(probes, key=lambda p: p.rate_hz)
            # Acceptance needs the probe to have reached its minimum counts within the time limit.
            verdict, why = self._judge(best, g, cfg.z_radial, cfg.radial_min_counts, 1)
            if verdict == "better":
                st.good, st.streak, improved = best, 0, True
                self.events.append(("accept_radial", best.x_um, best.y_um))
                continue  # a new square around the better point
            if verdict == "inconclusive":
                # No probe is better, but the best cannot be told from g either (too close, or
                # too few counts): logged, then treated like a worse square. A square kept at
                # its size would repeat itself, and when its probes straddle the peak only a
                # smaller square gets closer.
                self.events.append(("inconclusive_radial", best.x_um, best.y_um, why))
            st.streak += 1
            if st.streak >= cfg.worse_to_back:
                yield from self._back_to_good(st)
                return improved
            # No probe is better: the peak lies inside the square, so tighten it.
            st.radial_step_um = max(s * cfg.shrink_factor, cfg.radial_min_step_um)
            self.events.append(("radial_shrink", st.radial_step_um))

    def _back_to_good(self, st: HAState):
        """Return to the last good point and count there again (a fresh baseline; the source may drift)."""
        g = st.good
        assert g is not None  # set by run() before any search
        self.events.append(("back_to_good", g.xyz))
        st.good = yield from self._probe(*g.xyz, st.phase)

    def _reinit(self, st: HAState, task: AlignTask):
        """Repeated failure: back to Z0 at the best lateral point, with the initial steps."""
        self.events.append(("reinit",))
        st.reinits, st.failed_cycles, st.phase = st.reinits + 1, 0, "axial"
        self._reset_steps(st)
        assert st.good is not None  # set by run() before any search
        st.good = yield from self._probe(st.good.x_um, st.good.y_um, task.z0_um, "axial")
