"""The actuated input fibre: a stage in cylindrical coordinates over the coupling bench.

The stage holds the input fibre at ``(r, theta, z)`` [um, rad, um]: ``x = r cos(theta)``,
``y = r sin(theta)`` is the lateral position in the stage frame and ``z`` the lens
separation. The bench's *misalignment* is where the true optimum sits now, in the same frame:
nominally ``(0, 0, Z0)``; thermal drift and vibration move it. Moving takes the time of the
slowest axis at the stage speed plus a settling time; measuring takes its integration time.
Nothing here knows about SimPy: callers add up the times the methods return.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .coupling import Coupling, WorldCoupling
from .detector import Detector

__all__ = ["Stage", "Bench", "cartesian", "cylindrical"]


def cartesian(r_um: float, theta_rad: float) -> tuple[float, float]:
    """``(x, y)`` of a cylindrical lateral position [um] (floats or arrays)."""
    if isinstance(r_um, float) and isinstance(theta_rad, float):  # the hot path: plain math, no numpy call
        return r_um * math.cos(theta_rad), r_um * math.sin(theta_rad)
    return r_um * np.cos(theta_rad), r_um * np.sin(theta_rad)


def cylindrical(x_um: float, y_um: float) -> tuple[float, float]:
    """``(r, theta)`` of a lateral position, theta wrapped to (-pi, pi] [um, rad]."""
    return math.hypot(x_um, y_um), math.atan2(y_um, x_um)


@dataclass(frozen=True)
class Stage:
    """Travel limits and speed of the fibre stage.

    Attributes:
        r_max_um: lateral travel radius [um].
        z_min_um, z_max_um: axial travel [um] (lens separation).
        speed_um_per_s: speed of each axis; axes move together [um/s].
        settle_s: settling time after a move [s].
    """

    r_max_um: float
    z_min_um: float
    z_max_um: float
    speed_um_per_s: float
    settle_s: float

    def clip(self, r_um: float, theta_rad: float, z_um: float) -> tuple[float, float, float]:
        """The nearest reachable position (r >= 0, r <= r_max, z within travel)."""
        if r_um < 0:  # a negative radius is the point on the other side of the axis
            r_um, theta_rad = -r_um, theta_rad + math.pi
        theta_rad = math.atan2(math.sin(theta_rad), math.cos(theta_rad))  # wrapped to (-pi, pi]
        z = float(z_um)
        return min(float(r_um), self.r_max_um), theta_rad, (self.z_min_um if z < self.z_min_um else min(z, self.z_max_um))

    def travel_time_s(self, start: tuple[float, float, float], end: tuple[float, float, float]) -> float:
        """Time to move between two cylindrical positions and settle [s]."""
        x0, y0 = cartesian(start[0], start[1])
        x1, y1 = cartesian(end[0], end[1])
        longest = max(abs(x1 - x0), abs(y1 - y0), abs(end[2] - start[2]))
        if longest == 0.0:
            return 0.0
        return longest / self.speed_um_per_s + self.settle_s


@dataclass
class Bench:
    """The input fibre on its stage, the coupling optics and the detector.

    Attributes:
        coupling: the Gaussian-mode coupling model.
        detector: the detector at the output fibre.
        stage: travel limits and speed.
        source_rate_hz: photons per second entering the input fibre's mode (pairs x 1 arm):
            ``brightness_rel(T) * pair_rate_per_mW * pump_power_mW``; the mission updates it.
        optimum_offset_um: where the optimum sits relative to nominal ``(0, 0, Z0)``, as
            ``(dx, dy, dz)`` [um]; the mission's drift and vibration move it.
        position: the stage position ``(r_um, theta_rad, z_um)``.
        world: the true coupling with tilt and aberration (:class:`~mission.source.coupling.WorldCoupling`);
            None: the ideal Gaussian bench of ``coupling`` (the paper's).
        tilt_rad: the beam-to-fibre tilt now ``(about x, about y)`` [rad] (with ``world`` only).
    """

    coupling: Coupling
    detector: Detector
    stage: Stage
    source_rate_hz: float
    optimum_offset_um: tuple[float, float, float] = (0.0, 0.0, 0.0)
    position: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))
    world: WorldCoupling | None = None
    tilt_rad: tuple[float, float] = (0.0, 0.0)

    @property
    def z0_um(self) -> float:
        """The nominal optimum lens separation (no offset, no tilt), derived from the optics [um].

        On the world's bench it is the aberrated lens's (found numerically): where the fibre was
        aligned on the ground, and what the satellite knows as Z0.
        """
        if self.world is not None:
            return self.world.nominal_optimum[2]
        return self.coupling.optimum_z_um

    def efficiency(self, position: tuple[float, float, float] | None = None) -> float:
        """The true coupling efficiency at ``position`` (default: where the stage is)."""
        r, th, z = self.position if position is None else position
        x, y = cartesian(float(r), float(th))
        dx, dy, dz = self.optimum_offset_um
        # The optimum moved by dz: the optics see the separation z - dz.
        if self.world is not None:
            return self.world.efficiency_scalar(x - dx, y - dy, float(z) - dz, *self.tilt_rad)
        return self.coupling.efficiency_scalar(x - dx, y - dy, float(z) - dz)

    def peak_efficiency(self) -> float:
        """The coupling at the true optimum now (the world's: with the tilt of now)."""
        if self.world is not None:
            return self.world.optimum(*self.tilt_rad)[3]
        return self.coupling.peak_efficiency

    def optimum_position(self) -> tuple[float, float, float]:
        """The stage position of peak coupling now ``(r, theta, z)`` (the truth: only the oracle may read it)."""
        dx, dy, dz = self.optimum_offset_um
        if self.world is not None:
            x, y, z, _ = self.world.optimum(*self.tilt_rad)
            r, th = cylindrical(x + dx, y + dy)
            return r, th, z + dz
        r, th = cylindrical(dx, dy)
        return r, th, self.z0_um + dz

    def expected_rate_hz(self, position: tuple[float, float, float] | None = None) -> float:
        """The mean registered count rate at ``position`` [1/s]."""
        return float(self.detector.rate(self.source_rate_hz * self.efficiency(position)))

    @property
    def max_rate_hz(self) -> float:
        """The theoretical maximum count rate: the registered rate at perfect alignment now [1/s] (the truth)."""
        return float(self.detector.rate(self.source_rate_hz * self.peak_efficiency()))

    def move_to(self, r_um: float, theta_rad: float, z_um: float) -> float:
        """Move the stage (clipped to its travel) and return the time it took [s]."""
        target = self.stage.clip(r_um, theta_rad, z_um)
        elapsed = self.stage.travel_time_s(self.position, target)
        self.position = target
        return elapsed

    def measure(self, rng: np.random.Generator, integration_s: float, min_counts: int | None = None) -> tuple[int, float]:
        """Count photons at the current position.

        Args:
            rng: the random stream of this run.
            integration_s: the gate length, or the time limit when ``min_counts`` is given [s].
            min_counts: stop early once this many counts are registered.

        Returns:
            ``(counts, elapsed_s)``.
        """
        photons = self.source_rate_hz * self.efficiency()
        if min_counts is None:
            return int(self.detector.count(rng, photons, integration_s)), float(integration_s)
        return self.detector.count_until(rng, photons, int(min_counts), float(integration_s))
