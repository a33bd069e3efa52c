"""The one interface every alignment controller implements.

A controller is *sans-IO*: its :meth:`Controller.run` is a generator that yields requests
(:class:`MoveTo`, :class:`Measure`) and receives their results (the position reached, a
:class:`Reading`). It never touches time or the bench itself, so the same controller code
runs in three places:

* the alignment benchmark, where :func:`mission.controllers.drive.run_trial` executes the
  requests against a fixed bench and adds up the time each takes;
* the mission, where :func:`mission.controllers.drive.align_process` executes them as a
  SimPy process (``yield env.timeout(dt)``) while the orbit, temperature and drift go on;
* for SAC, the gymnasium environment, whose steps are the same move-then-count pairs.

Example::

    class Stay(Controller):
        name = "stay"
        def run(self, task, rng):
            reading = yield Measure(31.0)
            while True:
                reading = yield Measure(31.0)
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..source.bench import Stage
from .onboard import LocalPeakRule

__all__ = ["MoveTo", "Measure", "Reading", "AlignTask", "Controller", "Request"]


@dataclass(frozen=True)
class MoveTo:
    """Move the input fibre to ``(r, theta, z)`` [um, rad, um]; the reply is the position reached."""

    r_um: float
    theta_rad: float
    z_um: float


@dataclass(frozen=True)
class Measure:
    """Count photons at the current position.

    Attributes:
        integration_s: the gate length; with ``min_counts``, the longest the count may take [s].
        min_counts: stop as soon as this many counts are registered (None: a fixed gate).
    """

    integration_s: float
    min_counts: int | None = None


Request = MoveTo | Measure


@dataclass(frozen=True)
class Reading:
    """The result of a :class:`Measure`: counts registered over ``elapsed_s`` at ``position``."""

    counts: int
    elapsed_s: float
    position: tuple[float, float, float]

    @property
    def rate_hz(self) -> float:
        """The measured count rate [1/s]."""
        return self.counts / self.elapsed_s if self.elapsed_s > 0 else 0.0


@dataclass(frozen=True)
class AlignTask:
    """What a controller may know when it starts.

    Attributes:
        max_rate_hz: the theoretical maximum count rate at perfect alignment, predicted from
            the crystal temperature (the paper's ``c_max``) [1/s].
        noise_rate_hz: the expected dark + background rate (from a dark measurement) [1/s].
        z0_um: the nominal optimum lens separation, from the optics [um].
        stage: the stage's travel limits and speed.
        start: the stage position when the controller takes over ``(r, theta, z)``.
        success_fraction: aligned when a measured rate reaches this share of ``max_rate_hz``.
        time_limit_s: the longest the controller may run [s] (paper: 3600 s).
        success_min_counts: a reading counts as "aligned" only with at least this many counts;
            a shorter one that reaches the target is confirmed by the driver (see
            :mod:`mission.controllers.drive`), so one lucky short gate is not success.
        local_peak: the driver's local-peak rule (:class:`~mission.controllers.onboard.LocalPeakRule`),
            the same for every controller: a wrong estimate of ``max_rate_hz`` must not make a
            controller chase an unreachable target; None: no rule (the paper's benchmark).
        truth: where the optimum really is ``(r, theta, z)``: set for the oracle only (None for
            every other controller, by construction of the task in the benchmark and the mission).
    """

    max_rate_hz: float
    noise_rate_hz: float
    z0_um: float
    stage: Stage
    start: tuple[float, float, float]
    success_fraction: float = 0.9
    time_limit_s: float = 3600.0
    success_min_counts: int = 0
    local_peak: LocalPeakRule | None = None
    #: Where the optimum really is (r, theta, z). Only the oracle is given it.
    truth: tuple[float, float, float] | None = None

    @property
    def target_rate_hz(self) -> float:
        """The count rate that means "aligned" [1/s]."""
        return self.success_fraction * self.max_rate_hz


class Controller:
    """Base class of the alignment controllers (subclasses set ``name`` and implement ``run``)."""

    name: str = "controller"
    #: Whether the controller is handed the truth (``AlignTask.truth``): the oracle alone.
    reads_truth: bool = False

    def run(self, task: AlignTask, rng: np.random.Generator) -> Generator[Request, Any, None]:
        """Yield requests until aligned or out of ideas; receive each request's result.

        The driver stops the generator as soon as a measurement reaches
        ``task.target_rate_hz`` or ``task.time_limit_s`` has passed, so a controller may
        simply loop forever.
        """
        raise NotImplementedError
        yield  # pragma: no cover  (makes this a generator for type checkers)
