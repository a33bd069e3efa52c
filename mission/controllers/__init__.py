"""Alignment controllers: one interface (:mod:`.base`), the drivers (:mod:`.drive`) and a registry.

* :mod:`.config` — every controller's scenario section and :data:`CONTROLLER_NAMES`;
* :mod:`.registry` — :func:`make_controller` and the name checks every command uses;
* :mod:`.heuristic`, :mod:`.sac`, :mod:`.sac_mission`, :mod:`.model_based`, :mod:`.spsa`, :mod:`.oracle` — the
  controllers (:mod:`.mdp` and :mod:`.mission_mdp`: the two SAC agents' states).

Importing the package is cheap (the scenario imports :mod:`.config`); the rest is imported on
first use of a name below. The training environment lives in :mod:`mission.rl`.
"""

from __future__ import annotations

from .._lazy import lazy_exports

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

__getattr__, __all__ = lazy_exports(__name__, _EXPORTS)
