"""The monitor's two triggers of a recalibration, as SimPy processes.

:meth:`Monitor.monitor` counts for a short gate every ``monitor.interval_s`` and asks for a
recalibration after ``confirmations`` low counts in a row; :meth:`Monitor.prepass` (with
``schedule.prepass_check``) counts once ``prepass_lead_s`` before each stretch of passes and
asks at once if the rate is below ``prepass_fraction`` of the prediction. Both compare with the
on-board estimate they are handed (``predicted``: never the simulator's truth); the
:class:`~mission.engine.alignment.Recalibrator` waits on :attr:`Monitor.requested`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .satellite import Satellite

__all__ = ["Monitor"]


class Monitor:
    """The low-count and pre-pass triggers of one satellite.

    Args:
        sat: the satellite.
        predicted: the on-board estimate of the count rate at perfect alignment now [1/s].
        monitor_rng: the random stream of the monitor's counts.
        prepass_rng: the random stream of the pre-pass counts.
    """

    def __init__(self, sat: Satellite, predicted: Callable[[], float], monitor_rng: np.random.Generator, prepass_rng: np.random.Generator):
        self.sat = sat
        self.env = sat.env
        self.predicted = predicted
        self.monitor_rng = monitor_rng
        self.prepass_rng = prepass_rng
        self.mon = sat.scenario.monitor
        self.sched = sat.scenario.schedule
        #: Succeeds (with the trigger's name) when a recalibration is asked for; then replaced by a fresh event.
        self.requested = self.env.event()

    def _ask(self, trigger: str) -> None:
        self.sat.mode = "waiting"
        self.requested.succeed(trigger)
        self.requested = self.env.event()

    def monitor(self):
        """Count briefly every ``interval_s``; ask for a recalibration after repeated low counts."""
        low = 0
        while True:
            yield self.env.timeout(self.mon.interval_s)
            if self.sat.mode != "nominal":
                low = 0
                continue
            self.sat.sync()
            counts, dt = self.sat.bench.measure(self.monitor_rng, self.mon.gate_s)
            predicted = self.predicted()
            low = low + 1 if counts / dt < self.mon.trigger_fraction * predicted else 0
            if low >= self.mon.confirmations:
                low = 0
                self._ask("monitor")

    def prepass(self):
        """Count once ``prepass_lead_s`` before each stretch of passes; ask for a recalibration if low."""
        s, orbit = self.sched, self.sat.orbit
        starts, edge = [], -1.0
        for p in orbit.passes:  # time-sorted; a pass starting inside the stretch before it is no new stretch
            if p.start_s > edge:
                starts.append(p.start_s)
            edge = max(edge, p.end_s)
        for start in starts:
            t = start - s.prepass_lead_s
            if t < self.env.now:
                continue
            yield self.env.timeout(t - self.env.now)
            if self.sat.mode != "nominal":  # already aligning or waiting for a window
                continue
            self.sat.sync()
            counts, dt = self.sat.bench.measure(self.prepass_rng, self.mon.gate_s)
            if counts / dt < s.prepass_fraction * self.predicted():
                self._ask("pre-pass")
