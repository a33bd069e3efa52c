"""Reinforcement learning: the paper's MDP as a gymnasium environment, training and export.

* :mod:`.env` — ``mission/FiberAlign-v0`` (gymnasium), the paper's MDP;
* :mod:`.mission_env` — ``mission/FiberAlignMission-v0``, the mission-grade MDP of ``sac_mission``;
* :mod:`.train` — stable-baselines3 SAC training with held-out evaluation and checkpoints;
* :mod:`.train_mission` — the same for ``sac_mission``, with its curriculum.

Needs the ``rl`` extra (torch, stable-baselines3, gymnasium). Running a trained policy does not:
:mod:`mission.controllers.sac` is numpy + safetensors only. Importing this package registers the
environment id with gymnasium.
"""

from __future__ import annotations

__all__ = ["ENV_ID", "MISSION_ENV_ID", "register"]

ENV_ID = "mission/FiberAlign-v0"
MISSION_ENV_ID = "mission/FiberAlignMission-v0"


def register() -> None:
    """Register ``mission/FiberAlign-v0`` and ``mission/FiberAlignMission-v0`` with gymnasium.

    Once; a one-line error without the rl extra.
    """
    try:
        import gymnasium as gym
    except ImportError:
        from ..errors import MissionError

        raise MissionError("the training environment needs the 'rl' extra: pip install torch==2.13.0 && pip install -e '.[rl]'") from None
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="mission.rl.env:FiberAlignEnv")
    if MISSION_ENV_ID not in gym.registry:
        gym.register(id=MISSION_ENV_ID, entry_point="mission.rl.mission_env:FiberAlignMissionEnv")


try:
    register()
except Exception:  # noqa: BLE001 - without gymnasium the package still imports; register() says why
    pass
