"""Alignment controllers: one interface (:mod:`.base`), the drivers (:mod:`.drive`) and a registry.

* :mod:`.config` — every controller's scenario section and :data:`CONTROLLER_NAMES`;
* :mod:`.registry` — :func:`make_controller` and the name checks every command uses;
* :mod:`.heuristic`, :mod:`.sac`, :mod:`.sac_mission`, :mod:`.model_based`, :mod:`.spsa`, :mod:`.oracle` — the
  controllers (:mod:`.mdp` and :mod:`.mission_mdp`: the two SAC agents' states).

Importing the package is cheap (the scenario imports :mod:`.config`); the rest is imported on
first use of a name below. The training environment lives in :mod:`mission.rl`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the names as mypy and editors see them (typed); at run time each loads on first use
    from .base import AlignTask as AlignTask
    from .base import Controller as Controller
    from .base import Measure as Measure
    from .base import MoveTo as MoveTo
    from .base import Reading as Reading
    from .config import (
        CONTROLLER_NAMES as CONTROLLER_NAMES,
    )
    from .registry import CONTROLLERS as CONTROLLERS
    from .registry import check_names as check_names
    from .registry import make_controller as make_controller
    from .registry import parse_names as parse_names

_EXPORTS = {
    "AlignTask": "base",
    "Controller": "base",
    "Measure": "base",
    "MoveTo": "base",
    "Reading": "base",
    "CONTROLLER_NAMES": "config",
    "CONTROLLERS": "registry",
    "check_names": "registry",
    "make_controller": "registry",
    "parse_names": "registry",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS, globals())
