"""The mission engine (SimPy): one run of (scenario, controller, seed) and what it recorded.

* :mod:`.config` — the ``mission``, ``monitor`` and ``schedule`` scenario sections;
* :mod:`.run` — :func:`run_mission`, :func:`orbit_for` and the summary row;
* :mod:`.satellite` — the satellite's processes (orbit events, thermal, power, disturbances);
* :mod:`.alignment` — the monitor, the scheduler and the controller's windows;
* :mod:`.orbitdata` — the orbit sampled for the engine.

Importing the package is cheap (the scenario imports :mod:`.config`); the rest is imported on
first use of a name below.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the names as mypy and editors see them (typed); at run time each loads on first use
    from .run import MissionResult as MissionResult
    from .run import orbit_for as orbit_for
    from .run import orbit_period_s as orbit_period_s
    from .run import run_mission as run_mission
    from .run import summarise as summarise

_EXPORTS = {
    "MissionResult": "run",
    "orbit_for": "run",
    "orbit_period_s": "run",
    "run_mission": "run",
    "summarise": "run",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS, globals())
