"""The controller registry: every name a user may type, and how each controller is built.

One place answers "is this a controller?" (:func:`check_names`) and "build it"
(:func:`make_controller`); the scenario's validation uses the same list of names
(:data:`~mission.controllers.config.CONTROLLER_NAMES`). The registry is the only code that
reads the scenario for a controller: each controller is handed its own small config.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, cast

from ..errors import MissionError
from .base import Controller
from .config import CONTROLLER_NAMES

if TYPE_CHECKING:
    from ..scenario import Scenario
    from .model_based import ModelBasedController
    from .sac_mission import SACMissionController

__all__ = ["CONTROLLER_NAMES", "CONTROLLERS", "check_names", "make_controller", "parse_names"]


def _oracle(scenario: Scenario) -> Controller:
    from .oracle import Oracle

    return Oracle()


def _ha(scenario: Scenario) -> Controller:
    from .heuristic import HeuristicController

    return HeuristicController(scenario.controllers.ha)


def _model(scenario: Scenario) -> ModelBasedController:
    from ..source.model import SourceModel
    from .model_based import ModelBasedController

    return ModelBasedController(scenario.controllers.model, SourceModel.from_config(scenario.source, scenario.bench))


def _spsa(scenario: Scenario) -> Controller:
    from .spsa import SPSAController

    return SPSAController(scenario.controllers.spsa)


def _sac(scenario: Scenario) -> Controller:
    from .sac import SACController

    return SACController.from_config(scenario.controllers.sac)


def _sac_mission(scenario: Scenario) -> Controller:
    from .sac_mission import SACMissionController

    # Its fallback is the scenario's own model-based controller (on_stall: model).
    return SACMissionController.from_config(scenario.controllers.sac_mission, scenario.controllers.ha, _model(scenario))


def _sac_mission_zero(scenario: Scenario) -> Controller:
    """The zero-policy control: sac_mission's hand-over machinery with a policy that never moves.

    The shipped policy with its output layer zeroed (``tanh(0) = 0``: every action is "stay"), so
    its counts, its stall and near-peak tests and its hand-over to the model are sac_mission's
    own. What sac_mission scores beyond this control is what the policy adds.
    """
    import numpy as np

    from .sac import Policy

    ctrl = cast("SACMissionController", _sac_mission(scenario))
    policy = ctrl.policy
    w, b = policy.weights[-1]
    ctrl.policy = Policy((*policy.weights[:-1], (np.zeros_like(w), np.zeros_like(b))), policy.meta)
    ctrl.name = "sac_mission_zero"
    return ctrl


def _sac_alone(scenario: Scenario) -> Controller:
    """The learned policy alone: sac_mission with ``on_stall: stop`` (no fallback; it gives the window back)."""
    import dataclasses

    from .sac_mission import SACMissionController

    cfg = dataclasses.replace(scenario.controllers.sac_mission, on_stall="stop")
    ctrl = SACMissionController.from_config(cfg, scenario.controllers.ha)
    ctrl.name = "sac_alone"
    return ctrl


#: How each controller is built from a scenario (the modules are imported on first use).
CONTROLLERS: dict[str, Callable[[Scenario], Controller]] = {
    "oracle": _oracle,
    "ha": _ha,
    "sac": _sac,
    "sac_mission": _sac_mission,
    "model": _model,
    "spsa": _spsa,
    "sac_mission_zero": _sac_mission_zero,
    "sac_alone": _sac_alone,
}
assert tuple(CONTROLLERS) == CONTROLLER_NAMES  # a programming invariant, not user input


def check_names(names: Iterable[str], where: str = "--controllers") -> list[str]:
    """The names as a list, or a :class:`MissionError` naming the first unknown one."""
    out = list(names)
    if not out:
        raise MissionError(f"{where}: name at least one controller, from: {', '.join(CONTROLLER_NAMES)}")
    for name in out:
        if name not in CONTROLLERS:
            raise MissionError(f"{where}: unknown controller {name!r}; choose from {', '.join(CONTROLLER_NAMES)}")
    return out


def parse_names(text: str, where: str = "--controllers") -> list[str]:
    """``"ha, sac"`` -> ``["ha", "sac"]``, checked (empty items are an error, not skipped)."""
    items = [c.strip() for c in text.split(",")]
    if any(not c for c in items):
        raise MissionError(f"{where}={text!r}: a comma-separated list of controller names, e.g. ha,sac (from: {', '.join(CONTROLLER_NAMES)})")
    return check_names(items, where)


def make_controller(name: str, scenario: Scenario) -> Controller:
    """Build the controller called ``name`` with the scenario's settings for it."""
    check_names([name], "controller")
    return CONTROLLERS[name](scenario)
