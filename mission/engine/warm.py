"""Importing this module readies a process for runs: the run's modules and the offline ephemeris.

A sweep's worker pool preloads it in its fork server (:mod:`mission.sweep.executor`), so every
worker starts with what each would otherwise import and load on its first task (~2 s: SimPy,
scipy.optimize, the controllers, the JPL ephemeris and the time scale), and the brightness
table of the default crystal (~0.2 s; the shipped scenarios fly it).
"""

from ..controllers import heuristic, model_based, oracle, spsa  # noqa: F401
from ..orbit import track  # noqa: F401
from ..orbit.ephemeris import load_ephemeris, load_timescale
from ..source import crystal  # noqa: F401
from ..source.config import BenchConfig, SourceConfig
from ..source.model import SourceModel
from . import alignment, orbitdata, run, satellite  # noqa: F401

load_timescale()
load_ephemeris()
SourceModel.from_config(SourceConfig(), BenchConfig()).crystal.brightness_rel(20.0)
