"""The one environment base of the two alignment MDPs (``FiberAlign-v0`` and ``FiberAlignMission-v0``).

Both are the same experiment: a fibre on an XYZ stage, a source at the benchmark's crystal
temperature, an episode that draws a start point and an optimum, moves the stage by each
action, counts photons for ``t_step_s`` and rewards the gain; it ends when a reading reaches
the target rate (*terminated*) or the simulated time reaches ``benchmark.time_limit_s``
(*truncated*). :class:`AlignmentEnv` holds that loop once; each MDP overrides only what
differs (on gymnasium's pattern of one ``Env`` with ``reset``/``step`` and the MDP in small
methods):

=====================  ==========================================  ==============================================
hook                   ``FiberAlign-v0`` (:mod:`.env`)              ``FiberAlignMission-v0`` (:mod:`.mission_env`)
=====================  ==========================================  ==============================================
``_start``             the benchmark's start, widened (Table S1)    the curriculum's start, optimum and source rate
``_first_state``       :class:`~mission.controllers.mdp.ObservationHistory`  :class:`~mission.controllers.mission_mdp.MissionObservation`
``_before_move``       nothing                                      the optimum drifts (random walk)
``_target``            ``(dr, dtheta, dz)``                         ``(dx, dy, dz)``
``_observe``           the paper's bonus reward                     + record and peak bonuses
``_stalled``           never                                        no progress for ``stall_steps``
=====================  ==========================================  ==============================================

The order of the random draws is fixed here (start, first count, then per step: the agent's
drift, the count), so a seed gives the same episodes whichever MDP is built on it.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from ..scenario import Scenario, load_scenario
from ..source.model import SourceModel

__all__ = ["AlignmentEnv"]


class AlignmentEnv(gym.Env):
    """One alignment episode on the benchmark's bench; subclasses define the MDP (see the module docstring).

    Args:
        scenario: a :class:`~mission.scenario.Scenario`, a path to one, or None for the embedded
            defaults (the Micius-like leo mission).

    Attributes:
        scenario: the scenario; ``cfg`` its agent section (``controllers.<section>``).
        model: the scenario's source model (the bench's optics, crystal and detector).
        bench: the bench the episodes run on (the benchmark's crystal temperature).
        z0_um: the nominal axial optimum [um].
        time_limit_s: an episode's simulated-time budget [s].
        clock_s: simulated time spent in this episode (moves and counts) [s].
    """

    metadata: dict[str, Any] = {"render_modes": []}
    #: the scenario's ``controllers`` section this MDP reads (``sac`` or ``sac_mission``).
    section = ""

    def __init__(self, scenario: Scenario | str | None = None):
        if scenario is None:
            self.scenario = Scenario()  # the embedded defaults: the Micius-like leo mission
        else:
            self.scenario = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        self.cfg: Any = getattr(self.scenario.controllers, self.section)
        self.model = model = SourceModel.from_config(self.scenario.source, self.scenario.bench)
        b = self.scenario.benchmark
        self.bench = model.bench(model.benchmark_temperature_C(b))
        self.z0_um = self.bench.z0_um
        self.time_limit_s = b.time_limit_s
        self.clock_s = 0.0
        self._rate = 0.0

    # -- the MDP: what each subclass defines ---------------------------------------------------
    @property
    def target_rate_hz(self) -> float:
        """The rate at which an episode is aligned (terminated) [1/s]."""
        raise NotImplementedError

    def _start(self, options: dict) -> None:
        """Draw this episode's start: place the stage and the optimum on ``self.bench``."""
        raise NotImplementedError

    def _first_state(self) -> np.ndarray:
        """The state after the first reading (``self._rate`` at the start position)."""
        raise NotImplementedError

    def _before_move(self) -> None:
        """What changes in the world before the agent's move (nothing by default)."""

    def _target(self, action: np.ndarray) -> tuple[float, float, float]:
        """The stage target ``(r, theta, z)`` of a normalised action."""
        raise NotImplementedError

    def _observe(self, previous_rate_hz: float) -> tuple[np.ndarray, float]:
        """The state and the reward after a new reading (``self._rate``), given the one before."""
        raise NotImplementedError

    def _stalled(self) -> bool:
        """Whether the episode ends early for lack of progress (never by default)."""
        return False

    def _min_counts(self) -> int | None:
        """Stop a count early at this many counts (None: count the whole ``t_step_s``)."""
        return None

    def _info(self) -> dict:
        return {"time_s": self.clock_s, "rate_hz": self._rate, "efficiency": self.bench.efficiency(), "aligned": self._rate >= self.target_rate_hz}

    # -- the loop, once --------------------------------------------------------------------------
    def _count(self) -> float:
        counts, dt = self.bench.measure(self.np_random, self.cfg.t_step_s, self._min_counts())
        self.clock_s += dt
        return counts / dt

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Draw a start (see ``_start``); count once there; return the state."""
        super().reset(seed=seed)
        self._start(options or {})
        self.clock_s = 0.0
        self._rate = self._count()
        return self._first_state(), self._info()

    def step(self, action):
        """Move by the action, count for ``t_step_s``, reward the gain."""
        self._before_move()
        self.clock_s += self.bench.move_to(*self._target(action))
        previous = self._rate
        self._rate = self._count()
        state, reward = self._observe(previous)
        terminated = self._rate >= self.target_rate_hz and self.clock_s <= self.time_limit_s
        truncated = (not terminated) and (self.clock_s >= self.time_limit_s or self._stalled())
        return state, float(reward), bool(terminated), bool(truncated), self._info()
