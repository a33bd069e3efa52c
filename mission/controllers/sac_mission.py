"""The mission-grade SAC controller: a translation-invariant policy with a model-based fallback.

It runs the policy on the state of :mod:`mission.controllers.mission_mdp` (positions relative
to the best point seen, rates relative to the predicted ``c_max``), one move + one count per
step; a count ends once it holds ``step_min_counts`` counts, at most ``t_step_s`` (near the
peak ~0.5 s instead of 5 s, at 1 % shot noise). A flight engineer's safety net sits around it.
The policy hands the window on when

* it is lost: ``stall_steps`` steps in which the best rate has not risen by
  ``progress_fraction`` of ``c_max``; or
* it is stuck near the peak: the best rate is over ``peak_fraction`` of ``c_max`` and
  ``peak_stall_steps`` steps brought no progress (the hybrid's shortcut: the model finishes
  what the policy would also finish, more slowly). Only with ``on_stall: model``.

Then, from the best point seen,

* ``on_stall: model`` (the default) hands the rest of the window to the model-based
  controller (:class:`~mission.controllers.model_based.ModelBasedController`), with every
  reading the policy took in this attempt in its likelihood; or
* ``on_stall: ha`` to the heuristic (:class:`~mission.controllers.heuristic.HeuristicController`;
  it jumps to Z0 there and searches with its statistical tests); or
* ``on_stall: stop`` ends the attempt, giving the window (and the battery) back.

Either way the attempt is marked: :attr:`SACMissionController.fallback` is true and
:meth:`SACMissionController.episode_record` returns ``{"fallback": ..., "fallback_step": ...,
"fallback_reason": "stall" | "peak"}``, which the mission's recalibration records and
:class:`~mission.controllers.drive.TrialResult` pick up. The policy file is the same
weights-only format as ``sac`` (:class:`~mission.controllers.sac.Policy`), so running it needs
neither torch nor SB3.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..errors import ModelFileError
from ..source.bench import cylindrical
from .base import AlignTask, Controller, Measure, MoveTo
from .config import HAConfig, SACMissionConfig
from .heuristic import HeuristicController
from .mission_mdp import MISSION_MDP_KEYS, MissionObservation, apply_mission_action, observation_size
from .model_based import ModelBasedController
from .sac import Policy, resolve_policy_path, train_hint

__all__ = ["SACMissionController", "check_mission_policy", "MISSION_TRAIN_HINT"]

MISSION_TRAIN_HINT = "sac_mission"  # the --agent of the hint (mission.controllers.sac.train_hint)


def check_mission_policy(policy: Policy, cfg: SACMissionConfig, path: str | Path) -> None:
    """Raise :class:`ModelFileError` unless ``policy`` was trained on ``cfg``'s mission MDP."""
    hint = train_hint(MISSION_TRAIN_HINT, fly=True)
    if policy.meta.get("agent") != "sac_mission":
        raise ModelFileError(f"policy {str(path)!r} is not a sac_mission policy (agent={policy.meta.get('agent')!r}): {hint}")
    n = observation_size(cfg)
    if policy.obs_size != n or policy.weights[-1][0].shape[0] != 3:
        raise ModelFileError(f"sac_mission policy {str(path)!r} expects a {policy.obs_size}-D state; the scenario's MDP has {n}-D: {hint}")
    trained = policy.meta.get("mdp", {})
    for key in MISSION_MDP_KEYS:
        if key in trained and not np.isclose(float(trained[key]), float(getattr(cfg, key))):
            raise ModelFileError(
                f"sac_mission policy {str(path)!r} was trained with {key}={trained[key]}, the scenario has "
                f"controllers.sac_mission.{key}={getattr(cfg, key)}: {hint}"
            )


class SACMissionController(Controller):
    """The mission-grade SAC agent (see the module docstring).

    Args:
        policy: the actor (``observation_size(cfg)`` inputs, 3 outputs).
        cfg: the MDP and fallback settings.
        ha_config: the heuristic's settings, for the fallback.
        model: the model-based controller, for ``on_stall: model`` (default: built with its
            default settings and the default source).

    Attributes:
        fallback: the current (or last) attempt stalled and was handed on.
        fallback_step: the policy step at which it was (None if not).
        fallback_reason: ``"stall"`` (``stall_steps`` without progress: the policy is lost) or
            ``"peak"`` (``peak_stall_steps`` without progress near the peak: the model finishes).
        steps: policy steps taken in the current (or last) attempt.
    """

    name = "sac_mission"

    def __init__(self, policy: Policy, cfg: SACMissionConfig, ha_config: HAConfig | None = None, model: ModelBasedController | None = None):
        self.policy = policy
        self.cfg = cfg
        self.ha = HeuristicController(ha_config)
        self._model = model
        self.fallback = False
        self.fallback_step: int | None = None
        self.fallback_reason: str | None = None
        self.steps = 0

    @classmethod
    def from_config(cls, cfg: SACMissionConfig, ha_config: HAConfig | None = None, model: ModelBasedController | None = None) -> SACMissionController:
        """Load ``cfg.model_path`` (a shipped name resolves inside the package) and check it fits."""
        path = resolve_policy_path(cfg.model_path)
        try:
            policy = Policy.load(path)
        except ModelFileError as exc:
            raise ModelFileError(str(exc).replace(train_hint(), train_hint(MISSION_TRAIN_HINT))) from None
        check_mission_policy(policy, cfg, path)
        return cls(policy, cfg, ha_config, model)

    @property
    def model(self) -> ModelBasedController:
        """The model-based controller of ``on_stall: model`` (built on first use)."""
        if self._model is None:
            self._model = ModelBasedController()
        return self._model

    def episode_record(self) -> dict:
        """What this attempt adds to its record: whether (and when) the fallback took over."""
        return {"fallback": bool(self.fallback), "fallback_step": self.fallback_step, "fallback_reason": self.fallback_reason}

    def _hand_over(self, obs: MissionObservation) -> bool:
        """The policy is lost (``stall_steps``) or stuck near the peak (``peak_stall_steps``)."""
        if obs.stalled:
            return True
        if self.cfg.on_stall != "model":
            return False  # the HA restarts with a blind jump to Z0: near the peak it would lose it
        near = obs.best_rate_hz >= self.cfg.peak_fraction * obs.max_rate_hz
        return near and obs.steps_since_progress >= self.cfg.peak_stall_steps

    def run(self, task: AlignTask, rng: np.random.Generator):
        self.fallback, self.fallback_step, self.fallback_reason, self.steps = False, None, None, 0
        cfg = self.cfg
        obs = MissionObservation(cfg, task.max_rate_hz, task.noise_rate_hz, task.stage)
        gate = Measure(cfg.t_step_s, cfg.step_min_counts or None)
        reading = yield gate
        readings = [reading]
        state = obs.reset(reading.position, reading.rate_hz)
        position = reading.position
        while not self._hand_over(obs):
            action = self.policy.act(state)
            position = yield MoveTo(*apply_mission_action(cfg, position, action))
            reading = yield gate
            readings.append(reading)
            self.steps += 1
            state = obs.push(reading.position, reading.rate_hz)
        self.fallback, self.fallback_step = True, self.steps
        self.fallback_reason = "stall" if obs.stalled else "peak"
        if cfg.on_stall == "stop":
            return
        # Hand the window on, from the best point seen.
        r, th = cylindrical(obs.best_xyz[0], obs.best_xyz[1])
        best = (float(r), float(th), obs.best_xyz[2])
        if cfg.on_stall == "model":
            yield MoveTo(*best)
            yield from self.model.run(dataclasses.replace(task, start=best), rng, history=readings)
        else:  # the HA starts with its own blind jump to Z0 at the best lateral position
            yield from self.ha.run(dataclasses.replace(task, start=best), rng)
