"""The paper's alignment MDP (Methods, "MDP formulation"; Supplementary Note 3, Table S1).

Shared by the gymnasium environment (training) and the SAC controller (benchmark and
mission), so that the policy sees exactly the observations it was trained on.

* **State**: the last ``observations`` (5) readings of ``(r, theta, z, c)``, flattened
  to 20 numbers, each normalised: ``r / r_scale``, ``theta / pi`` (wrapped to (-1, 1]),
  ``(z - Z0) / z_scale``, ``c / c_max``.
* **Action**: ``(dr, dtheta, dz)`` in [-1, 1]^3 scaled by ``r_step_max_um`` (72 um),
  ``theta_step_max_rad`` (pi) and ``z_step_max_um`` (563 um); ``r`` is clipped at 0.
* **Reward**: ``b(t) - p``, ``b = b0 * max(0, floor(dc / s_b))``, ``s_b = c_max / l_bonus``.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from .config import SACConfig

__all__ = ["SACConfig", "ObservationHistory", "bonus_reward", "apply_action", "training_start"]


def wrap_pi(theta: float) -> float:
    """An angle wrapped to (-pi, pi]."""
    return float(math.atan2(math.sin(theta), math.cos(theta)))


class ObservationHistory:
    """The rolling state of the MDP: the last N normalised readings.

    Args:
        cfg: the MDP settings.
        z0_um: the nominal optimum (the axial normalisation is centred there) [um].
        max_rate_hz: the theoretical maximum count rate c_max [1/s].
    """

    def __init__(self, cfg: SACConfig, z0_um: float, max_rate_hz: float):
        self.cfg = cfg
        self.z0_um = z0_um
        self.max_rate_hz = max_rate_hz
        self._buf: deque[np.ndarray] = deque(maxlen=cfg.observations)

    @property
    def size(self) -> int:
        """Length of the flattened state (4 x observations)."""
        return 4 * self.cfg.observations

    def encode(self, position: tuple[float, float, float], rate_hz: float) -> np.ndarray:
        """One normalised reading ``(r, theta, z, c)``."""
        r, th, z = position
        c = self.cfg
        return np.array([r / c.r_scale_um, wrap_pi(th) / math.pi, (z - self.z0_um) / c.z_scale_um, rate_hz / self.max_rate_hz], dtype=np.float32)

    def reset(self, position: tuple[float, float, float], rate_hz: float) -> np.ndarray:
        """Fill the history with the first reading repeated; return the state."""
        first = self.encode(position, rate_hz)
        self._buf.clear()
        for _ in range(self.cfg.observations):
            self._buf.append(first)
        return self.state()

    def push(self, position: tuple[float, float, float], rate_hz: float) -> np.ndarray:
        """Append a reading; return the state (oldest first)."""
        self._buf.append(self.encode(position, rate_hz))
        return self.state()

    def state(self) -> np.ndarray:
        """The flattened state, oldest reading first."""
        return np.concatenate(list(self._buf)).astype(np.float32)


def apply_action(cfg: SACConfig, position: tuple[float, float, float], action: np.ndarray) -> tuple[float, float, float]:
    """The target position of a normalised action (Methods, position update; r clipped at 0)."""
    a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
    r, th, z = position
    r_new = max(r + a[0] * cfg.r_step_max_um, 0.0)
    return r_new, wrap_pi(th + a[1] * cfg.theta_step_max_rad), z + a[2] * cfg.z_step_max_um


def bonus_reward(cfg: SACConfig, rate_hz: float, previous_rate_hz: float, max_rate_hz: float) -> float:
    """``b(t) - p`` of the paper's Methods ("Reward function")."""
    s_b = max_rate_hz / cfg.bonus_levels
    levels = math.floor((rate_hz - previous_rate_hz) / s_b)
    return cfg.success_bonus * max(0, levels) - cfg.step_penalty


def training_start(cfg: SACConfig, benchmark_start):
    """The start distribution the agent trains on: the benchmark's, widened where ``cfg`` says."""
    import dataclasses

    pick = lambda mine, theirs: theirs if mine is None else mine  # noqa: E731
    b = benchmark_start
    return dataclasses.replace(
        b,
        start_lateral_max_um=pick(cfg.train_start_lateral_max_um, b.start_lateral_max_um),
        start_axial_max_um=pick(cfg.train_start_axial_max_um, b.start_axial_max_um),
        optimum_lateral_max_um=pick(cfg.train_optimum_lateral_max_um, b.optimum_lateral_max_um),
        optimum_axial_max_um=pick(cfg.train_optimum_axial_max_um, b.optimum_axial_max_um),
    )
