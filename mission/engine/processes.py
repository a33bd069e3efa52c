"""The satellite's SimPy processes: the orbit's events, one process per vibration kind, the reference stepping.

``orbit_events`` fires the satellite's ``signals[kind]`` at each eclipse and pass crossing of the
precomputed orbit (then re-arms it), so that other processes can wait on them.

Each kind draws from its own named random stream of the run's seed (:mod:`mission.streams`), so
the knocks are the same whatever the controller does. A Poisson kind waits exponential gaps
(:func:`~mission.disturbances.poisson_gap_s`, then draws the knock's
:func:`~mission.disturbances.displacement`); an eclipse-exit kind (the structure's thermal snap)
waits for the satellite's ``eclipse_end`` signal and fires with its probability
(:func:`~mission.disturbances.eclipse_exit_knock`). A knock goes to the ``knock`` callable (the satellite's).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import simpy

from ..disturbances import VibrationEvent, displacement, eclipse_exit_knock, poisson_gap_s
from ..streams import event_stream, stream
from .orbitdata import OrbitData

#: What a vibration does: ``knock(kind_name, dxyz_um)`` (the satellite's ``knock``).
Knock = Callable[[str, np.ndarray], None]

__all__ = ["orbit_events", "start_vibrations", "reference_steps"]


def orbit_events(env: simpy.Environment, orbit: OrbitData, duration_s: float, signals: dict[str, simpy.Event]):
    """Fire ``signals[kind]`` at each eclipse and pass crossing up to ``duration_s`` (then re-arm it)."""
    for ev in orbit.events:
        if ev.t_s > duration_s:
            break
        if ev.t_s > env.now:
            yield env.timeout(ev.t_s - env.now)
        old = signals[ev.kind]
        signals[ev.kind] = env.event()
        old.succeed(ev)


def start_vibrations(env: simpy.Environment, events: Sequence[VibrationEvent], seed: int, knock: Knock, signals: dict[str, simpy.Event]) -> None:
    """Start one process per vibration kind; each calls ``knock`` (``signals``: the orbit's events)."""
    for event in events:
        rng = stream(seed, event_stream(event.name))
        if event.trigger == "poisson" and event.rate_per_day > 0:
            env.process(poisson_vibration(env, event, rng, knock))
        elif event.trigger == "eclipse_exit":
            env.process(eclipse_exit_vibration(event, rng, knock, signals))


def poisson_vibration(env: simpy.Environment, event: VibrationEvent, rng: np.random.Generator, knock: Knock):
    """A Poisson process of one vibration kind."""
    while True:
        yield env.timeout(poisson_gap_s(event, rng))
        knock(event.name, displacement(event, rng))


def eclipse_exit_vibration(event: VibrationEvent, rng: np.random.Generator, knock: Knock, signals: dict[str, simpy.Event]):
    """The thermal snap as the structure comes out of eclipse (drawn at every exit, fired with its probability).

    ``signals`` is re-armed by :func:`orbit_events` at each crossing, so it is read afresh each time.
    """
    while True:
        yield signals["eclipse_end"]
        d = eclipse_exit_knock(event, rng)
        if d is not None:
            knock(event.name, d)


def reference_steps(env: simpy.Environment, duration_s: float, step_s: float, step: Callable[[float, float], None]):
    """The reference stepping: ``step(t, dt)`` as one SimPy event per ``step_s`` (the satellite's ``_step``)."""
    while env.now < duration_s:
        dt = min(step_s, duration_s - env.now)  # the last step ends with the run
        step(float(env.now), dt)
        # A step is taken before anything else that happens at its start (as a batch reader
        # at t sees the step starting at t): an urgent event, not a normal timeout.
        tick = env.event()
        tick._ok, tick._value = True, None
        env.schedule(tick, simpy.core.URGENT, dt)
        yield tick
