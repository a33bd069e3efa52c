"""The mission-grade alignment MDP: a state that does not know where the optimum usually is.

The paper's state (:mod:`mission.controllers.mdp`) holds the absolute stage position
``(r, theta, (z - Z0))``, so its policy learns the benchmark's prior on where the optimum
sits; the mission's drift takes the optimum elsewhere and the policy is lost (issue 10). Here
nothing absolute enters the state:

* **Positions** are Cartesian ``(x, y, z)`` *relative to the best point seen* in this episode
  (the reading with the highest rate), ``dx / xy_scale``, ``dy / xy_scale``, ``dz / z_scale``.
  Translating the start and the optimum together translates every position by the same
  vector and leaves every difference, hence the state, unchanged.
* **Count rates** are relative to ``c_max``, the rate the crystal temperature predicts
  (``AlignTask.max_rate_hz``): ``c / c_max`` and a log-count feature of the excess over the
  expected noise, ``1 + ln(max(c - n, f c_max) / c_max) / ln(1/f)`` (``f = log_floor``):
  0 at the floor, 1 at the peak. For the Gaussian mode overlap ``ln(eta)`` is quadratic in
  the offset (Joyce & DeLoach 1984), so the log feature's differences between readings give
  the gradient even where the linear rate is buried in noise.
* **History**: the last ``observations`` readings (6 numbers each, oldest first), then two
  summary numbers: the best rate seen ``c_best / c_max`` and the steps since the last
  progress over the fallback budget (clipped to 1).
* **Travel limits** (``travel_limits``, the default): three more summary numbers, the stage's
  distances from where it is now to the edge of its lateral travel ``(r_max - r) / xy_step_max``
  and to the near and far axial ends ``(z - z_min) / z_step_max``, ``(z_max - z) / z_step_max``,
  each clipped to [0, 1]: 1 reads "more than one full step away", so away from the limits the
  state stays translation-invariant, and near one the policy can see that its travel ends
  (issue 22: a policy that could not drove the stage into the end stop). The limits are the
  stage's own, known on board.
* **Action**: ``(dx, dy, dz)`` in [-1, 1]^3 scaled by ``xy_step_max_um`` and ``z_step_max_um``,
  Cartesian, so no axis of the stage is special (the paper's ``(dr, dtheta)`` turns about the
  stage axis, which is an absolute position).
* **Reward**: the paper's ``b(t) - p`` (``b = b0 max(0, floor(dc / s_b))``) plus a record
  bonus ``k max(0, L_t - L_best)`` per e-fold by which a reading's excess rate beats the best
  so far, a signal where the paper's bonus is silent (far from the peak, below ``c_max / 20``),
  and an optional peak bonus ``peak_bonus max(0, ln(s_best / s_t))`` per e-fold by which the
  shortfall ``s = max(c_max - c, 0.01 c_max)`` shrinks against the best reading's (silent by
  default; near the peak the paper's bonus needs a 5 % jump in one step).

Pure numpy: the gymnasium environment (training) and the controller (benchmark, mission)
share it, so that the policy sees exactly what it was trained on.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..source.bench import Stage, cartesian, cylindrical
from .config import SACMissionConfig

__all__ = [
    "MissionObservation",
    "apply_mission_action",
    "mission_reward",
    "READING_SIZE",
    "SUMMARY_SIZE",
    "LIMITS_SIZE",
    "MISSION_MDP_KEYS",
    "observation_size",
]

READING_SIZE = 6
SUMMARY_SIZE = 2
LIMITS_SIZE = 3
#: The settings a sac_mission policy must have been trained with.
MISSION_MDP_KEYS = ("t_step_s", "xy_step_max_um", "z_step_max_um", "observations", "xy_scale_um", "z_scale_um", "log_floor", "stall_steps", "travel_limits")
#: Relative positions are clipped to +/- this many scale units (the observation space's bounds).
POSITION_CLIP = 10.0


def observation_size(cfg: SACMissionConfig) -> int:
    """Length of the flattened state."""
    return READING_SIZE * cfg.observations + SUMMARY_SIZE + (LIMITS_SIZE if cfg.travel_limits else 0)


class MissionObservation:
    """The rolling, translation-invariant state of one episode (see the module docstring).

    Args:
        cfg: the MDP settings.
        max_rate_hz: ``c_max`` predicted from the crystal temperature [1/s].
        noise_rate_hz: the expected dark + background rate [1/s].
        stage: the stage's travel limits (:class:`~mission.source.bench.Stage`); needed with
            ``cfg.travel_limits``.

    Attributes:
        best_xyz, best_rate_hz: the best reading so far (Cartesian position [um], rate [1/s]).
        steps_since_progress: steps since the best rate last rose by ``progress_fraction`` c_max.
    """

    def __init__(self, cfg: SACMissionConfig, max_rate_hz: float, noise_rate_hz: float, stage: Stage | None = None):
        if cfg.travel_limits and stage is None:
            raise ValueError("travel_limits: the observation needs the stage's travel limits")
        self.cfg = cfg
        self.stage = stage
        self._here = (0.0, 0.0, 0.0)
        self.max_rate_hz = float(max_rate_hz)
        self.noise_rate_hz = float(noise_rate_hz)
        self._readings: deque[tuple[float, float, float, float]] = deque(maxlen=cfg.observations)
        self.best_xyz = (0.0, 0.0, 0.0)
        self.best_rate_hz = -math.inf
        self._progress_rate_hz = -math.inf
        self.steps_since_progress = 0

    @property
    def size(self) -> int:
        return observation_size(self.cfg)

    def log_level(self, rate_hz: float) -> float:
        """The log-count feature in [0, 1]: 0 at or below the floor, 1 at ``c_max`` over noise."""
        f = self.cfg.log_floor
        excess = max(rate_hz - self.noise_rate_hz, f * self.max_rate_hz)
        return 1.0 + math.log(excess / self.max_rate_hz) / math.log(1.0 / f)

    def reset(self, position: tuple[float, float, float], rate_hz: float) -> np.ndarray:
        """Start an episode at ``position`` (r, theta, z) with its first reading; return the state."""
        self._readings.clear()
        self.best_rate_hz = -math.inf
        self._progress_rate_hz = -math.inf
        self.steps_since_progress = 0
        xyz = self._xyz(position)
        self._here = (float(position[0]), float(position[1]), float(position[2]))
        self._update_best(xyz, rate_hz)
        for _ in range(self.cfg.observations):
            self._readings.append((*xyz, rate_hz))
        return self.state()

    def push(self, position: tuple[float, float, float], rate_hz: float) -> np.ndarray:
        """Add a reading; return the state."""
        xyz = self._xyz(position)
        self._here = (float(position[0]), float(position[1]), float(position[2]))
        self.steps_since_progress += 1
        self._update_best(xyz, rate_hz)
        self._readings.append((*xyz, rate_hz))
        return self.state()

    @staticmethod
    def _xyz(position: tuple[float, float, float]) -> tuple[float, float, float]:
        x, y = cartesian(position[0], position[1])
        return float(x), float(y), float(position[2])

    def _update_best(self, xyz: tuple[float, float, float], rate_hz: float) -> None:
        if rate_hz > self.best_rate_hz:
            self.best_xyz, self.best_rate_hz = xyz, float(rate_hz)
        if rate_hz >= self._progress_rate_hz + self.cfg.progress_fraction * self.max_rate_hz:
            self._progress_rate_hz = float(rate_hz)
            self.steps_since_progress = 0

    def state(self) -> np.ndarray:
        """The flattened state: each reading (oldest first), then the two summary numbers."""
        c, (bx, by, bz) = self.cfg, self.best_xyz
        out = []
        for x, y, z, rate in self._readings:
            out += [(x - bx) / c.xy_scale_um, (y - by) / c.xy_scale_um, (z - bz) / c.z_scale_um, rate / self.max_rate_hz, self.log_level(rate)]
            out.append(self.log_level(rate) - self.log_level(self.best_rate_hz))
        out += [self.best_rate_hz / self.max_rate_hz, min(self.steps_since_progress / c.stall_steps, 1.0)]
        if c.travel_limits:
            out += self.limit_distances()
        s = np.asarray(out, dtype=np.float32)
        return np.clip(s, -POSITION_CLIP, POSITION_CLIP)

    def limit_distances(self) -> list[float]:
        """The stage's distances to its lateral edge and its two axial ends, in full steps, clipped to [0, 1]."""
        st, c = self.stage, self.cfg
        assert st is not None
        r, _, z = self._here
        return [
            min(max((st.r_max_um - r) / c.xy_step_max_um, 0.0), 1.0),
            min(max((z - st.z_min_um) / c.z_step_max_um, 0.0), 1.0),
            min(max((st.z_max_um - z) / c.z_step_max_um, 0.0), 1.0),
        ]

    @property
    def stalled(self) -> bool:
        """No progress for ``stall_steps`` steps: time for the fallback."""
        return self.steps_since_progress >= self.cfg.stall_steps


def apply_mission_action(cfg: SACMissionConfig, position: tuple[float, float, float], action: np.ndarray) -> tuple[float, float, float]:
    """The target ``(r, theta, z)`` of a normalised Cartesian action from ``position``."""
    a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
    x, y = cartesian(position[0], position[1])
    r, th = cylindrical(float(x) + a[0] * cfg.xy_step_max_um, float(y) + a[1] * cfg.xy_step_max_um)
    return float(r), float(th), float(position[2]) + a[2] * cfg.z_step_max_um


def mission_reward(cfg: SACMissionConfig, obs: MissionObservation, rate_hz: float, previous_rate_hz: float, best_before_hz: float) -> float:
    """The paper's ``b - p`` plus the record bonus and the peak bonus (see the module docstring)."""
    s_b = obs.max_rate_hz / cfg.bonus_levels
    b = cfg.success_bonus * max(0, math.floor((rate_hz - previous_rate_hz) / s_b))
    f = cfg.log_floor
    gain = (obs.log_level(rate_hz) - obs.log_level(best_before_hz)) * math.log(1.0 / f)  # in e-folds
    reward = b - cfg.step_penalty + cfg.record_bonus * max(0.0, gain)
    if cfg.peak_bonus > 0:  # e-folds by which the shortfall from c_max shrank against the best reading's
        floor = 0.01 * obs.max_rate_hz
        shortfall = max(obs.max_rate_hz - rate_hz, floor)
        before = max(obs.max_rate_hz - best_before_hz, floor) if math.isfinite(best_before_hz) else obs.max_rate_hz
        reward += cfg.peak_bonus * max(0.0, math.log(before / shortfall))
    return reward
