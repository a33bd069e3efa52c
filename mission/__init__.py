"""mission: a discrete-event simulator for satellites that keep an entangled-photon source aligned.

The physics lives in :mod:`mission.source`, :mod:`mission.orbit` and :mod:`mission.thermal`;
the alignment controllers in :mod:`mission.controllers`; scenarios are loaded and validated
by :func:`mission.scenario.load_scenario`.
"""

from .errors import MissionError, ModelFileError, ScenarioError

__version__ = "0.1.0"

__all__ = ["MissionError", "ModelFileError", "ScenarioError", "__version__"]


def _register_env_if_gymnasium_is_loaded() -> None:
    """Register ``mission/FiberAlign-v0`` when gymnasium is already imported (cheaply: never imports it)."""
    import sys

    if "gymnasium" in sys.modules:
        from .rl import register

        register()


_register_env_if_gymnasium_is_loaded()
