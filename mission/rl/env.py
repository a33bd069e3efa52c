"""``mission/FiberAlign-v0``: the paper's fibre-alignment MDP as a gymnasium environment.

## Description
The input fibre of an SPDC source's fibre-to-fibre coupler is misaligned; each step the agent
moves it and counts photons for ``t_step_s`` (31 s), and is rewarded for count-rate gains
(paper, Methods, "MDP formulation"). The source is fixed during an episode; the optimum and
the start point are drawn from the scenario's ``benchmark.start`` distribution, widened by
``controllers.sac.train_*`` (domain randomisation: the mission's drifts reach further than the
benchmark's start points).

## Action space
``Box(-1, 1, (3,), float32)``: ``(dr, dtheta, dz)`` normalised, scaled by
``controllers.sac.r_step_max_um`` (72 um), ``theta_step_max_rad`` (pi) and ``z_step_max_um``
(563 um). The radius is clipped at 0 and the stage's travel limits hold.

## Observation space
``Box(float32, (20,))``: the last 5 readings ``(r / 100 um, theta / pi, (z - Z0) / 1000 um,
c / c_max)``, oldest first (see :mod:`mission.controllers.mdp`).

| index | reading | bounds |
|---|---|---|
| 4k+0 | r / r_scale | [0, r_max / r_scale] |
| 4k+1 | theta / pi | [-1, 1] |
| 4k+2 | (z - Z0) / z_scale | [(z_min - Z0) / z_scale, (z_max - Z0) / z_scale] |
| 4k+3 | c / c_max | [0, 1 / (dead time x c_max)] |

## Rewards
``b - p`` with ``b = 0.6 * max(0, floor(dc / (c_max / 20)))`` and ``p = 0.01``: between
``-p`` and ``0.6 * 20 * (1/(tau c_max)) - p``; in practice in [-0.01, 12].

## Starting state
The fibre at a random start point, the optimum displaced at random (the training distribution
above); the first reading is
counted at the start (``t_step_s``) and fills the history.

## Episode end
*Terminated* when a reading reaches ``success_fraction`` (90 %) of ``c_max`` (aligned);
*truncated* when the simulated time (moves + counts) reaches ``benchmark.time_limit_s``
(3600 s).

## Arguments
``gymnasium.make("mission/FiberAlign-v0")`` (the embedded default scenario, Micius-like leo) or
``gymnasium.make("mission/FiberAlign-v0", scenario=...)`` with a path or a
:class:`mission.scenario.Scenario`. The id is registered by ``import mission`` when gymnasium is
already imported, by ``import mission.rl``, or on demand with the module prefix
``gymnasium.make("mission:mission/FiberAlign-v0")``.

## Version history
* v0: the paper's MDP (20-D state, 3-D action, bonus reward), time-limit truncation.
"""

from __future__ import annotations

from typing import cast

import numpy as np
from gymnasium import spaces

from ..controllers.mdp import ObservationHistory, apply_action, bonus_reward, training_start
from ..experiment.trials import draw_start
from ..scenario import Scenario
from . import ENV_ID
from .base import AlignmentEnv

__all__ = ["FiberAlignEnv", "ENV_ID"]


class FiberAlignEnv(AlignmentEnv):
    """The fibre-alignment MDP of the paper (see the module docstring for the tables)."""

    section = "sac"

    def __init__(self, scenario: Scenario | str | None = None):
        super().__init__(scenario)
        b = self.scenario.benchmark
        self.max_rate_hz = self.bench.max_rate_hz
        self._target_rate_hz = b.success_fraction * self.max_rate_hz
        self.history = ObservationHistory(self.cfg, self.z0_um, self.max_rate_hz)
        self.start_distribution = training_start(self.cfg, b.start)
        st, c = self.bench.stage, self.cfg
        tau = self.bench.detector.dead_time_s
        c_hi = 1.0 / (tau * self.max_rate_hz) if tau > 0 else 1e6
        lo = np.array([0.0, -1.0, (st.z_min_um - self.z0_um) / c.z_scale_um, 0.0], dtype=np.float32)
        hi = np.array([st.r_max_um / c.r_scale_um, 1.0, (st.z_max_um - self.z0_um) / c.z_scale_um, c_hi], dtype=np.float32)
        n = c.observations
        self.observation_space = spaces.Box(np.tile(lo, n), np.tile(hi, n), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)

    @property
    def target_rate_hz(self) -> float:
        """``success_fraction`` (90 %) of ``c_max``."""
        return self._target_rate_hz

    def _clip(self, obs: np.ndarray) -> np.ndarray:
        box = cast(spaces.Box, self.observation_space)  # gym.Env types it as a bare Space; ours is a Box
        return np.clip(obs, box.low, box.high)

    def _start(self, options: dict) -> None:
        """A start point and an optimum from the (widened) benchmark distribution."""
        start, offset = draw_start(self.start_distribution, self.z0_um, self.np_random)
        self.bench.optimum_offset_um = offset
        self.bench.position = self.bench.stage.clip(*start)

    def _first_state(self) -> np.ndarray:
        return self._clip(self.history.reset(self.bench.position, self._rate))

    def _target(self, action: np.ndarray) -> tuple[float, float, float]:
        return apply_action(self.cfg, self.bench.position, action)

    def _observe(self, previous_rate_hz: float) -> tuple[np.ndarray, float]:
        reward = bonus_reward(self.cfg, self._rate, previous_rate_hz, self.max_rate_hz)
        return self._clip(self.history.push(self.bench.position, self._rate)), reward
