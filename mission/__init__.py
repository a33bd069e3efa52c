"""mission: a discrete-event simulator for satellites that keep an entangled-photon source aligned.

The Python API (:mod:`mission.api`): :func:`load_scenario`, ``scenario.replace(**{"a.b": v})``,
:func:`simulate` (a mission run as DataFrames) and :func:`benchmark` (the paper's alignment
experiment). The physics lives in :mod:`mission.source`, :mod:`mission.orbit` and
:mod:`mission.thermal`; the controllers in :mod:`mission.controllers`; the engine in
:mod:`mission.engine`; the command line in :mod:`mission.cli` (``mission --help``).
"""

from . import _startup  # noqa: F401 - first of all: the command's start-up Ctrl-C handler (mission/_startup.py)

# isort: split
from typing import TYPE_CHECKING

from ._lazy import lazy_exports
from ._version import __version__
from .errors import MissionError, ModelFileError, ScenarioError

__all__ = [
    "BenchmarkResult",
    "MissionError",
    "ModelFileError",
    "Scenario",
    "ScenarioError",
    "SimulationResult",
    "__version__",
    "benchmark",
    "load_scenario",
    "simulate",
]


if TYPE_CHECKING:  # the names as mypy and editors see them (typed); at run time each loads on first use
    from .api import BenchmarkResult as BenchmarkResult
    from .api import SimulationResult as SimulationResult
    from .api import benchmark as benchmark
    from .api import load_scenario as load_scenario
    from .api import simulate as simulate
    from .scenario import (
        Scenario as Scenario,
    )

#: The API, imported on first use so that ``python -m mission.scenario`` (and every command) starts
#: without importing more than it needs.
_API = {"BenchmarkResult": "api", "SimulationResult": "api", "benchmark": "api", "load_scenario": "api", "simulate": "api", "Scenario": "scenario"}


__getattr__, __dir__, _ = lazy_exports(__name__, _API, globals())


def _register_env_if_gymnasium_is_loaded() -> None:
    """Register ``mission/FiberAlign-v0`` when gymnasium is already imported (cheaply: never imports it)."""
    import sys

    if "gymnasium" in sys.modules:
        from .rl import (
            register as register,
        )

        register()


_register_env_if_gymnasium_is_loaded()
