"""The standard noisy optimiser: SPSA on the log count rate over the stage's (x, y, z).

Simultaneous-perturbation stochastic approximation, implemented as in J. C. Spall,
"Implementation of the simultaneous perturbation algorithm for stochastic optimization",
IEEE Trans. Aerosp. Electron. Syst. 34, 817 (1998):

* gains ``a_k = a / (k + 1 + A)^alpha`` and ``c_k = c / (k + 1)^gamma`` with Spall's
  practical exponents ``alpha = 0.602``, ``gamma = 0.101`` and ``A`` ~10 % of the iterations;
* ``Delta_k`` with independent +/-1 (Bernoulli) components;
* the gradient estimate ``g_ki = (y(theta + c_k Delta) - y(theta - c_k Delta)) / (2 c_k Delta_ki)``
  and the step ``theta_{k+1} = theta_k - a_k g_k``, projected onto the stage's travel (the
  paper's step-by-step summary, steps 1-5, and its remark on constraints).

The loss is ``y = -ln(max(rate - noise, floor))``: the signal above the dark/background rate,
whose logarithm is exactly quadratic in the lateral offset (the Gaussian coupling), so one
gain suits the whole lateral range. The coordinates are scaled per axis (lateral ~10 um,
axial ~100 um: the peak is ~150x wider along z). The controller keeps the best point it has
measured and, after every ``iterations_per_restart`` iterations, goes back there, counts once
more and restarts the gain sequence from it (the driver stops it as soon as a count reaches
the target). No line searches, no models: this is the baseline, tuned only modestly.
"""

from __future__ import annotations

import numpy as np

from ..source.bench import cartesian, cylindrical
from .base import AlignTask, Controller, Measure, MoveTo
from .config import SPSAConfig

__all__ = ["SPSAConfig", "SPSAController", "gain_sequences"]


def gain_sequences(cfg: SPSAConfig, k) -> tuple[np.ndarray, np.ndarray]:
    """Spall's gains ``a_k = a / (k + 1 + A)^alpha`` and ``c_k = c / (k + 1)^gamma`` for k = 0, 1, ..."""
    k = np.asarray(k, dtype=float)
    return cfg.a / (k + 1 + cfg.stability_A) ** cfg.alpha, cfg.c / (k + 1) ** cfg.gamma


class SPSAController(Controller):
    """SPSA on ``-ln(signal rate)`` over (x, y, z), from the start's lateral position at Z0.

    Args:
        cfg: the settings.
    """

    name = "spsa"

    def __init__(self, cfg: SPSAConfig | None = None):
        self.cfg = cfg or SPSAConfig()

    def run(self, task: AlignTask, rng: np.random.Generator):
        cfg, st = self.cfg, task.stage
        scale = np.array([cfg.lateral_scale_um, cfg.lateral_scale_um, cfg.axial_scale_um])
        origin = np.array([0.0, 0.0, task.z0_um])
        floor = cfg.floor_fraction * max(task.noise_rate_hz, 1.0)

        def physical(u):
            x, y, z = origin + scale * u
            r, th = cylindrical(x, y)
            return st.clip(r, th, z)

        def scaled(pos):
            x, y = cartesian(pos[0], pos[1])
            return (np.array([x, y, pos[2]]) - origin) / scale

        def project(u):
            return scaled(physical(u))  # the nearest point within the stage's travel

        def loss(reading):
            return -np.log(max(reading.rate_hz - task.noise_rate_hz, floor))

        x0, y0 = cartesian(task.start[0], task.start[1])
        theta = project((np.array([x0, y0, task.z0_um]) - origin) / scale)
        best_u, best_y = theta.copy(), np.inf
        while True:
            for k in range(cfg.iterations_per_restart):
                ak, ck = gain_sequences(cfg, k)
                delta = rng.choice([-1.0, 1.0], size=3)
                ys = []
                for sign in (1.0, -1.0):
                    reached = yield MoveTo(*physical(theta + sign * ck * delta))
                    reading = yield Measure(cfg.gate_s)
                    y = loss(reading)
                    if y < best_y:
                        best_u, best_y = scaled(reached), y
                    ys.append(y)
                g = (ys[0] - ys[1]) / (2 * ck * delta)
                theta = project(theta - np.clip(ak * g, -cfg.max_step, cfg.max_step))
            theta = best_u.copy()  # back to the best point measured; count there, restart the gains
            yield MoveTo(*physical(theta))
            best_y = loss((yield Measure(cfg.gate_s)))
