"""Gaussian-mode fibre-to-fibre coupling through two fibre focusers.

The bench: the input fibre's mode (waist ``w0`` at the fibre tip) is imaged by a thin lens
(focal length ``f``, tip-to-lens spacing ``s``) into a free-space waist; the fixed output
fibre has the same kind of focuser, whose mode, traced backwards, has its own free-space
waist. The actuated coordinate ``z`` is the distance between the two lenses, and ``(x, y)``
the lateral offset of the input fibre's axis. The coupling efficiency is the overlap of the
two fundamental Gaussian modes.

Sources:
    * Waist imaging by a thin lens: S. A. Self, "Focusing of spherical Gaussian beams",
      Appl. Opt. 22, 658 (1983), eqs. (9a)-(9b).
    * Overlap of two Gaussian modes with axial and lateral offsets: W. B. Joyce and
      B. C. DeLoach, "Alignment of Gaussian beams", Appl. Opt. 23, 4187 (1984);
      D. Marcuse, "Loss analysis of single-mode fiber splices", Bell Syst. Tech. J. 56,
      703 (1977). Written here in the complex-beam-parameter form
      ``eta = [2 sqrt(Re a1 Re a2) / |a1 + a2*|]^2 exp(-2 Re(a1 a2* / (a1 + a2*)) r^2)``,
      with ``E ~ exp(-a rho^2)`` and ``a = i k / (2 q)``: the exact overlap of two
      Gaussians, equal to Joyce & DeLoach's closed form without tilt.

All lengths are in micrometres (the natural unit of the bench); wavelengths in nm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["FocusedMode", "Coupling", "image_waist", "mode_overlap"]


def image_waist(waist_um: float, distance_um: float, focal_um: float, wavelength_um: float) -> tuple[float, float]:
    """The waist radius and position produced by a thin lens from a Gaussian waist.

    Args:
        waist_um: the object waist radius (1/e^2 intensity) [um].
        distance_um: distance from the object waist to the lens [um].
        focal_um: lens focal length [um].
        wavelength_um: wavelength in the medium [um].

    Returns:
        ``(image_waist_um, image_distance_um)``: the new waist radius and its distance
        after the lens (Self 1983, eqs. 9a-9b).
    """
    z_r = np.pi * waist_um**2 / wavelength_um
    d = distance_um - focal_um
    denom = d**2 + z_r**2
    magnification = focal_um / np.sqrt(denom)
    image_distance = focal_um + d * focal_um**2 / denom
    return float(magnification * waist_um), float(image_distance)


def mode_overlap(
    waist1_um: float,
    waist2_um: float,
    axial_um: np.ndarray | float,
    lateral_um: np.ndarray | float,
    wavelength_um: float,
) -> np.ndarray:
    """Power coupling between two fundamental Gaussian modes.

    Args:
        waist1_um, waist2_um: the two waist radii (1/e^2 intensity) [um].
        axial_um: distance between the waist planes [um] (sign does not matter).
        lateral_um: lateral offset between the beam axes [um].
        wavelength_um: wavelength in the medium between them [um].

    Returns:
        The efficiency in [0, 1], broadcast over ``axial_um`` and ``lateral_um``.
    """
    k = 2 * np.pi / wavelength_um
    d = np.asarray(axial_um, dtype=float)
    r = np.asarray(lateral_um, dtype=float)
    z1 = np.pi * waist1_um**2 / wavelength_um
    z2 = np.pi * waist2_um**2 / wavelength_um
    # Beam 1 seen at the waist plane of beam 2: q1 = d + i z1; beam 2 at its waist: q2 = i z2.
    a1 = 1j * k / (2 * (d + 1j * z1))
    a2c = np.conj(1j * k / (2 * (1j * z2)))
    s = a1 + a2c
    amplitude = (2 * np.sqrt(a1.real * a2c.real) / np.abs(s)) ** 2
    return amplitude * np.exp(-2 * (a1 * a2c / s).real * r**2)


@dataclass(frozen=True)
class FocusedMode:
    """A single-mode fibre behind a thin lens: its free-space waist and where it sits.

    Attributes:
        mode_field_diameter_um: the fibre's mode-field diameter at the wavelength [um].
        focal_length_um: the focuser's focal length [um].
        fibre_to_lens_um: distance from the fibre tip to the lens [um].
    """

    mode_field_diameter_um: float
    focal_length_um: float
    fibre_to_lens_um: float

    def waist(self, wavelength_um: float) -> tuple[float, float]:
        """``(waist_um, waist_distance_um)``: the free-space waist and its distance from the lens."""
        return image_waist(self.mode_field_diameter_um / 2, self.fibre_to_lens_um, self.focal_length_um, wavelength_um)


@dataclass(frozen=True)
class Coupling:
    """Coupling efficiency of the bench as a function of the input fibre's position.

    Attributes:
        input: the actuated input fibre's focuser.
        output: the fixed output fibre's focuser.
        wavelength_nm: the photons' wavelength (degenerate SPDC: 2 x pump) [nm].
        medium_index: refractive index between the lenses (1 in vacuum).
    """

    input: FocusedMode
    output: FocusedMode
    wavelength_nm: float = 1550.0
    medium_index: float = 1.0

    @property
    def _lam_um(self) -> float:
        return self.wavelength_nm * 1e-3 / self.medium_index

    @cached_property
    def _waists(self) -> tuple[float, float, float, float]:
        w1, s1 = self.input.waist(self._lam_um)
        w2, s2 = self.output.waist(self._lam_um)
        return w1, s1, w2, s2

    def efficiency(self, x_um, y_um, z_um) -> np.ndarray:
        """The coupling efficiency at lateral offset (x, y) and lens separation z [um]."""
        w1, s1, w2, s2 = self._waists
        axial = np.asarray(z_um, dtype=float) - (s1 + s2)
        lateral = np.hypot(x_um, y_um)
        return mode_overlap(w1, w2, axial, lateral, self._lam_um)

    def efficiency_scalar(self, x_um: float, y_um: float, z_um: float) -> float:
        """:meth:`efficiency` of one position, in real arithmetic without numpy (the engine's hot path).

        The overlap of :func:`mode_overlap` with ``a1 = k (z1 + i d) / (2 (d^2 + z1^2))`` and
        ``a2* = k / (2 z2)`` written out in real and imaginary parts; agrees with it to rounding.
        """
        half_k, z1, beta, axial0 = self._scalar_constants
        d = z_um - axial0
        den = d * d + z1 * z1
        re, im = half_k * z1 / den, half_k * d / den
        sr = re + beta
        s2 = sr * sr + im * im
        amplitude = 4.0 * re * beta / s2
        kappa = 2.0 * beta * (re * sr + im * im) / s2
        return amplitude * math.exp(-kappa * (x_um * x_um + y_um * y_um))

    @cached_property
    def _scalar_constants(self) -> tuple[float, float, float, float]:
        w1, s1, w2, s2 = self._waists
        lam = self._lam_um
        k = 2 * math.pi / lam
        z1 = math.pi * w1**2 / lam
        z2 = math.pi * w2**2 / lam
        return 0.5 * k, z1, k / (2 * z2), s1 + s2

    @cached_property
    def optimum_z_um(self) -> float:
        """The lens separation of peak coupling [um], found by maximising the overlap.

        For two waists this is where the waist planes coincide; it is found numerically so
        the answer stays right if the model grows (tilt, apertures).
        """
        from scipy.optimize import minimize_scalar  # lazily: a CLI's --help needs no scipy.optimize

        w1, s1, w2, s2 = self._waists
        guess = s1 + s2
        span = 20 * np.pi * max(w1, w2) ** 2 / self._lam_um
        res = minimize_scalar(
            lambda z: -float(self.efficiency(0.0, 0.0, z)),
            bounds=(guess - span, guess + span), method="bounded", options={"xatol": 1e-6},
        )
        return float(res.x)

    @cached_property
    def peak_efficiency(self) -> float:
        """The coupling at the optimum (1 for matched waists)."""
        return float(self.efficiency(0.0, 0.0, self.optimum_z_um))

    def _half_width(self, fraction: float, along: str) -> float:
        from scipy.optimize import brentq

        target = fraction * self.peak_efficiency
        z0 = self.optimum_z_um

        def g(u: float) -> float:
            if along == "lateral":
                return float(self.efficiency(u, 0.0, z0)) - target
            return float(self.efficiency(0.0, 0.0, z0 + u)) - target

        hi = 1.0
        while g(hi) > 0:
            hi *= 2
        return float(brentq(g, 0.0, hi, xtol=1e-9))

    def lateral_tolerance_um(self, fraction: float = np.exp(-2)) -> float:
        """The lateral offset at which coupling falls to ``fraction`` of its peak [um]."""
        return self._half_width(fraction, "lateral")

    def axial_tolerance_um(self, fraction: float = np.exp(-2)) -> float:
        """The axial displacement (beyond the optimum) at which coupling falls to ``fraction`` of peak [um]."""
        return self._half_width(fraction, "axial")

    @property
    def waists_um(self) -> tuple[float, float]:
        """The free-space waist radii of the input and output focusers [um]."""
        w1, _, w2, _ = self._waists
        return w1, w2
