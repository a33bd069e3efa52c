"""The satellite's knowledge of its source: an on-board peak-rate estimate and a measured noise rate.

No controller, monitor, scheduler or success rule may read the simulator's truth (the true peak
rate, the true dark + background, where the optimum is); they read this estimate, the counts and
the stage positions. Pure: no SimPy, no random numbers of its own (the caller counts).

**Peak rate.** The satellite carries a ground calibration of the source's brightness against
the crystal temperature, ``B_cal(T)`` (the crystal's curve shifted by its calibration error),
and the registered count rate it measured at its last confirmed peak, ``m_p`` at ``T_p``. The
estimate of the registered rate at perfect alignment at temperature ``T`` scales the signal (the
photon part, before the detector's dead time ``tau``) by the calibration::

    R_p = g^-1(m_p) - n,   c_max(T) = g(R_p B_cal(T) / B_cal(T_p) + n),   g(R) = R / (1 + R tau)

(``n`` the noise rate before dead time; ``g`` non-paralysable, Knoll, *Radiation Detection and
Measurement*, 4th ed., eq. 4.26). At the start ``m_p = (1 + onboard.peak_rate_bias) x`` the true
aligned rate: the error a ground calibration carries into orbit. The world then drifts in ways the
estimate does not follow (pump ageing, detector efficiency, tilt, aberration): only measurements
move it.

**Updates** (:meth:`OnboardEstimate.confirm`), the same for every controller:

* a recalibration accepted at a confirmed local peak (:class:`LocalPeakRule`, applied by the
  driver): the estimate becomes the confirmed rate (``"local_peak"``);
* a recalibration that succeeded with a confirmed rate above the estimate by three standard
  deviations of its count: the estimate rises to it (``"raised"``; a too-low estimate is
  corrected only by a reading that beats it clearly).

**Noise.** A shutter count of ``onboard.noise_gate_s``: ``n_hat = N / S``, error ``sqrt(N) / S``
(Poisson).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from .config import OnboardConfig

__all__ = ["LocalPeakRule", "OnboardEstimate"]


@dataclass(frozen=True)
class LocalPeakRule:
    """When a driver stops a controller at a confirmed local peak (see :class:`~mission.controllers.config.OnboardConfig`).

    Attributes:
        stall_s: controller time without progress after which the best point is confirmed [s].
        progress_fraction: progress = a reading beats the best by this share of the estimate.
        min_counts: readings with fewer counts do not count as a best.
        confirm_counts: counts of the referee's confirmation at the best point.
        floor_fraction: a confirmed best below this share of the estimate is not accepted.
        lateral_step_um, axial_step_um: the neighbours the referee compares the best point with
            (0: none), from the optics' design (:meth:`steps_for`).
        neighbour_counts: counts at each neighbour.
    """

    stall_s: float
    progress_fraction: float = 0.01
    min_counts: int = 1000
    confirm_counts: int = 100_000
    floor_fraction: float = 0.8
    lateral_step_um: float = 0.0
    axial_step_um: float = 0.0
    neighbour_counts: int = 10_000

    @staticmethod
    def steps_for(lateral_radius_um: float, rayleigh_um: float) -> tuple[float, float]:
        """The neighbour steps from the design coupling: a quarter of its 1/e^2 lateral radius, half its Rayleigh range."""
        return 0.25 * lateral_radius_um, 0.5 * rayleigh_um

    @classmethod
    def from_config(cls, cfg: OnboardConfig, lateral_radius_um: float = 0.0, rayleigh_um: float = 0.0) -> LocalPeakRule | None:
        """The rule of an ``onboard`` section (None when ``local_peak_stall_s`` is null), with the design's neighbour steps."""
        if cfg.local_peak_stall_s is None:
            return None
        lat, ax = cls.steps_for(lateral_radius_um, rayleigh_um)
        return cls(
            cfg.local_peak_stall_s,
            cfg.local_peak_progress,
            cfg.local_peak_min_counts,
            cfg.local_peak_confirm_counts,
            cfg.local_peak_floor,
            lat,
            ax,
            cfg.local_peak_neighbour_counts,
        )

    @classmethod
    def for_source(cls, cfg: OnboardConfig, coupling) -> LocalPeakRule | None:
        """:meth:`from_config` with the steps of a design :class:`~mission.source.coupling.Coupling` (what is known on board)."""
        w1, w2 = coupling.waists_um
        lam = coupling.wavelength_nm * 1e-3 / coupling.medium_index
        return cls.from_config(cfg, coupling.lateral_tolerance_um(), math.pi * 0.5 * (w1 * w1 + w2 * w2) / lam)


def _g(true_hz: float, tau_s: float) -> float:
    return true_hz / (1.0 + true_hz * tau_s)


def _g_inv(measured_hz: float, tau_s: float) -> float:
    return measured_hz / max(1.0 - measured_hz * tau_s, 1e-9)


@dataclass
class OnboardEstimate:
    """The flight software's peak-rate estimate and noise measurement (see the module docstring).

    Args:
        calibration: the ground calibration ``B_cal(T)``, relative brightness at crystal temperature T.
        dead_time_s: the detector's dead time (its datasheet value) [s].
        peak_rate_hz: the registered rate believed at perfect alignment at ``peak_temperature_C`` [1/s].
        peak_temperature_C: the crystal temperature of that belief [C].
        noise_rate_hz: the measured dark + background registered rate [1/s].
        noise_sigma_hz: its statistical error [1/s].

    Attributes:
        updates: ``(kind, old_hz, new_hz)`` of every change of the estimate, in order.
    """

    calibration: Callable[[float], float]
    dead_time_s: float
    peak_rate_hz: float
    peak_temperature_C: float
    noise_rate_hz: float = 0.0
    noise_sigma_hz: float = 0.0
    updates: list[tuple[str, float, float]] = field(default_factory=list)
    _cal_peak: float = field(default=float("nan"), repr=False)

    def __post_init__(self) -> None:
        self._cal_peak = max(float(self.calibration(self.peak_temperature_C)), 1e-300)

    @classmethod
    def start(
        cls,
        cfg: OnboardConfig,
        calibration: Callable[[float], float],
        dead_time_s: float,
        true_peak_rate_hz: float,
        temperature_C: float,
        noise_counts: int,
        noise_gate_s: float,
    ) -> OnboardEstimate:
        """The estimate at launch: ``(1 + bias) x`` the true aligned rate, the noise from a first shutter count.

        ``true_peak_rate_hz`` is the world's, handed over once by the simulator as the ground
        calibration's outcome: with ``bias = 0`` a perfect calibration.
        """
        est = cls(calibration, dead_time_s, (1.0 + cfg.peak_rate_bias) * float(true_peak_rate_hz), float(temperature_C))
        est.measure_noise(noise_counts, noise_gate_s)
        return est

    def measure_noise(self, counts: int, gate_s: float) -> None:
        """A shutter count: the noise rate and its Poisson error from ``counts`` over ``gate_s``."""
        self.noise_rate_hz = counts / gate_s
        self.noise_sigma_hz = math.sqrt(max(counts, 1)) / gate_s

    def max_rate_hz(self, temperature_C: float) -> float:
        """The estimated registered rate at perfect alignment with the crystal at ``temperature_C`` [1/s]."""
        if temperature_C == self.peak_temperature_C:
            return self.peak_rate_hz
        tau = self.dead_time_s
        n = _g_inv(min(self.noise_rate_hz, self.peak_rate_hz), tau)
        signal = max(_g_inv(self.peak_rate_hz, tau) - n, 0.0)
        return _g(signal * float(self.calibration(temperature_C)) / self._cal_peak + n, tau)

    def confirm(self, rate_hz: float, temperature_C: float, local_peak: bool, counts: int = 0) -> str:
        """A recalibration ended aligned with a confirmed rate ``rate_hz`` (of ``counts`` counts) at ``temperature_C``.

        Returns the update made: ``"local_peak"``: accepted at a confirmed local peak, the estimate
        becomes that rate; ``"raised"``: a success above the estimate by three standard deviations
        of its count (``rate > c_max (1 + 3 / sqrt(counts))``: 3 % at 10^4 counts; a lucky reading at
        the peak must not lift the estimate out of reach), which rises to it; ``""``: unchanged.
        """
        believed = self.max_rate_hz(temperature_C)
        if local_peak:
            kind = "local_peak"
        elif counts > 0 and rate_hz > believed * (1.0 + 3.0 / math.sqrt(counts)):
            kind = "raised"
        else:
            return ""
        self.updates.append((kind, believed, float(rate_hz)))
        self.peak_rate_hz, self.peak_temperature_C = float(rate_hz), float(temperature_C)
        self._cal_peak = max(float(self.calibration(temperature_C)), 1e-300)
        return kind
