"""The satellite's SimPy processes: the orbit's events and one process per vibration kind.

``orbit_events`` fires the satellite's ``signals[kind]`` at each eclipse and pass crossing of the
precomputed orbit (then re-arms it), so that other processes can wait on them.

Each kind draws from its own named random stream of the run's seed (:mod:`mission.streams`), so
the knocks are the same whatever the controller does. A Poisson kind waits exponential gaps
(:func:`~mission.disturbances.poisson_gap_s`, the same draws as
:func:`~mission.disturbances.poisson_knocks`); an eclipse-exit kind (the structure's thermal snap)
waits for the satellite's ``eclipse_end`` signal and fires with its probability
(:func:`~mission.disturbances.eclipse_exit_knock`). A knock goes to ``Satellite.knock``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..disturbances import VibrationEvent, displacement, eclipse_exit_knock, poisson_gap_s
from ..streams import event_stream, stream

if TYPE_CHECKING:
    from .satellite import Satellite

__all__ = ["orbit_events", "start_vibrations"]


def orbit_events(sat: Satellite):
    """Fire ``sat.signals[kind]`` at each eclipse and pass crossing (then re-arm it)."""
    env = sat.env
    for ev in sat.orbit.events:
        if ev.t_s > sat.duration_s:
            break
        if ev.t_s > env.now:
            yield env.timeout(ev.t_s - env.now)
        old = sat.signals[ev.kind]
        sat.signals[ev.kind] = env.event()
        old.succeed(ev)


def start_vibrations(sat: Satellite, events: Sequence[VibrationEvent], seed: int) -> None:
    """Start one process per vibration kind on the satellite's SimPy environment."""
    for event in events:
        rng = stream(seed, event_stream(event.name))
        if event.trigger == "poisson" and event.rate_per_day > 0:
            sat.env.process(poisson_vibration(sat, event, rng))
        elif event.trigger == "eclipse_exit":
            sat.env.process(eclipse_exit_vibration(sat, event, rng))


def poisson_vibration(sat: Satellite, event: VibrationEvent, rng: np.random.Generator):
    """A Poisson process of one vibration kind."""
    while True:
        yield sat.env.timeout(poisson_gap_s(event, rng))
        sat.knock(event.name, displacement(event, rng))


def eclipse_exit_vibration(sat: Satellite, event: VibrationEvent, rng: np.random.Generator):
    """The thermal snap as the structure comes out of eclipse (drawn at every exit, fired with its probability)."""
    while True:
        yield sat.signals["eclipse_end"]
        d = eclipse_exit_knock(event, rng)
        if d is not None:
            sat.knock(event.name, d)
