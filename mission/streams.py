"""Named random streams: one generator per source of randomness of a run, keyed by its name.

Every source (the mount's creep, each vibration event kind, the monitor's counts, the
alignment counts) draws from its own stream, spawned from the run's seed by name::

    SeedSequence(seed, spawn_key=(ROOT_KEY, crc32(name)))

so a stream depends only on ``(seed, name)``: not on the controller, not on the order of the
events in the scenario, not on how many numbers another source drew. Together with draws
that are made whether or not they matter (a sigma of 0 still draws its normals, see
:mod:`mission.disturbances`), changing one knob of a sweep variant leaves every other
realisation untouched, and every controller of a (seed, segment) faces the same disturbances
(common random numbers; STYLE.md, rule 15).
"""

from __future__ import annotations

import zlib

import numpy as np

__all__ = ["ALIGNMENT", "CREEP", "MONITOR", "PREPASS", "ROOT_KEY", "event_stream", "stream"]

#: First spawn-key word of every named stream (keeps them apart from other uses of the seed).
ROOT_KEY = 0x6D69_7373  # "miss"
CREEP = "creep"
MONITOR = "monitor"
ALIGNMENT = "alignment"
PREPASS = "prepass"  #: the pre-pass counts (schedule.prepass_check)


def event_stream(event_name: str) -> str:
    """The stream name of one vibration event kind (its times, triggers and sizes)."""
    return f"event:{event_name}"


def stream(seed: int, name: str) -> np.random.Generator:
    """The generator of stream ``name`` of the run seeded ``seed``."""
    key = zlib.crc32(name.encode("utf-8"))
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(ROOT_KEY, key)))
