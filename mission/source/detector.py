"""Photon counting: rates, Poisson counts, dark counts and a non-paralysable dead time.

The singles rate reaching the detector is ``R = B_rel(T) * R_pair * P_pump * eta(x, y, z) *
eta_det + dark + background`` (DESIGN.md, "Counting"). A non-paralysable detector of dead time
``tau`` registers ``m = R / (1 + R tau)`` (G. F. Knoll, *Radiation Detection and Measurement*,
4th ed., eq. 4.26). Registered counts in a gate of length ``S`` are drawn as Poisson with mean
``m S``: the dead time makes real counts slightly sub-Poissonian (variance ``m S (1 - m tau)^2``,
Knoll ch. 4), which at ``m tau < 0.1`` changes the spread by < 20 % and is neglected.

Counting until a number of counts or a time limit (what the heuristic's "minimum counts"
measurements do) is exact for a Poisson process: the time to the N-th count is Gamma(N, m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Detector", "registered_rate"]


def registered_rate(true_rate_hz, dead_time_s: float):
    """The rate a non-paralysable detector registers [1/s] (Knoll eq. 4.26)."""
    rate = np.asarray(true_rate_hz, dtype=float)
    return rate / (1.0 + rate * dead_time_s)


@dataclass(frozen=True)
class Detector:
    """A single-photon detector behind the output fibre.

    Attributes:
        efficiency: detection efficiency (0-1].
        dark_count_rate_hz: dark counts [1/s].
        background_rate_hz: stray light and pump leakage reaching the detector [1/s].
        dead_time_s: non-paralysable dead time [s].
    """

    efficiency: float
    dark_count_rate_hz: float
    background_rate_hz: float
    dead_time_s: float

    @property
    def noise_rate_hz(self) -> float:
        """Dark plus background rate before dead time [1/s]."""
        return self.dark_count_rate_hz + self.background_rate_hz

    def rate(self, photon_rate_hz):
        """The registered count rate for photons arriving at ``photon_rate_hz`` [1/s]."""
        true = np.asarray(photon_rate_hz, dtype=float) * self.efficiency + self.noise_rate_hz
        return registered_rate(true, self.dead_time_s)

    def count(self, rng: np.random.Generator, photon_rate_hz, integration_s):
        """Poisson counts registered over ``integration_s`` seconds."""
        return rng.poisson(self.rate(photon_rate_hz) * np.asarray(integration_s, dtype=float))

    def count_until(self, rng: np.random.Generator, photon_rate_hz: float, min_counts: int, max_s: float) -> tuple[int, float]:
        """Count until ``min_counts`` are registered or ``max_s`` has passed.

        Returns:
            ``(counts, elapsed_s)``: exactly ``min_counts`` at the Gamma-distributed time it
            took, or the Poisson count over ``max_s`` if that came first.
        """
        rate = float(self.rate(photon_rate_hz))
        if min_counts <= 0:
            return 0, 0.0
        if rate > 0:
            t_n = rng.gamma(min_counts, 1.0 / rate)
            if t_n <= max_s:
                return int(min_counts), float(t_n)
        # The N-th count did not arrive in time: given that, counts in [0, max_s] are Poisson
        # conditioned on < N; rejection keeps it exact and N is small where this happens.
        for _ in range(64):
            n = int(rng.poisson(rate * max_s))
            if n < min_counts:
                return n, float(max_s)
        return int(min_counts) - 1, float(max_s)
