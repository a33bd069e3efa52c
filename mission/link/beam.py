"""The Gaussian-beam downlink: diffraction, aperture clipping, pointing and the receiver's share of the beam.

A TEM00 beam of 1/e^2 intensity radius ``w0`` leaves the transmit telescope with a flat phase
front. After a range ``L`` its radius is (Siegman, *Lasers* (1986), eq. 17.5-13)

    w(L) = w0 sqrt(1 + (L / z_R)^2),   z_R = pi w0^2 / lambda,

so ``w ~ lambda L / (pi w0)`` in the far field, where every satellite link lives (``z_R`` is
~20 km for a 0.13 m waist at 1550 nm; the range is >= 500 km).

**Aperture clipping.** The transmit aperture of radius ``a`` passes the share
``1 - exp(-2 a^2 / w0^2)`` of the power. It is counted as a power loss only: the diffraction
rings of the hard edge are neglected and the far field is the untruncated Gaussian's. For
``w0 <= a / 1.12`` (the default, Klein & Degnan's optimum) the clipping costs 8 % and the
on-axis far-field intensity of the truncated beam is within ~10 % of the Gaussian's
(Klein & Degnan, Appl. Opt. 13, 2134 (1974)).

**Pointing.** A random pointing error of rms ``sigma`` per axis [rad] (2-D Gaussian) smears the
mean intensity into a Gaussian of radius ``W`` with ``W^2 = w^2 + 4 (sigma L)^2`` and peak
lowered by ``w^2 / W^2`` (the convolution of two Gaussians); a constant bias ``theta_b`` puts
the receiver ``theta_b L`` off the mean axis.

**Receiver.** A circular aperture of radius ``a_R`` centred on the mean axis collects
``1 - exp(-2 a_R^2 / W^2)`` (exact for the smeared Gaussian); off axis by ``b`` the share is
that times ``exp(-2 b^2 / W^2)`` (exact for ``a_R << W``, as every ground telescope is). In the
far field with no pointing error this is the Friis transmission equation with the Gaussian
transmit gain ``8 pi^2 w0^2 / lambda^2``: ``eta = pi^2 w0^2 D_R^2 / (2 lambda^2 L^2)``.

Turbulence (beam wander and scintillation) is not modelled: in a downlink the beam crosses
the atmosphere only in its last ~20 km, where it is already metres wide, so the wander is
small against the beam (an assumption of this model; uplinks are where turbulence dominates).
"""

from __future__ import annotations

import numpy as np

__all__ = ["rayleigh_range_m", "beam_radius_m", "clipping_transmission", "optimal_waist_m", "collected_fraction"]

#: Klein & Degnan's ratio aperture radius / waist for the most on-axis far-field intensity.
KLEIN_DEGNAN_RATIO = 1.12


def rayleigh_range_m(waist_m: float, wavelength_m: float) -> float:
    """The Rayleigh range ``pi w0^2 / lambda`` [m]."""
    return float(np.pi * waist_m**2 / wavelength_m)


def beam_radius_m(range_m, waist_m: float, wavelength_m: float):
    """The 1/e^2 intensity radius of the beam at ``range_m`` [m] (Siegman eq. 17.5-13)."""
    z_r = rayleigh_range_m(waist_m, wavelength_m)
    return waist_m * np.sqrt(1.0 + (np.asarray(range_m, float) / z_r) ** 2)


def clipping_transmission(aperture_m: float, waist_m: float) -> float:
    """The share of a Gaussian beam of radius ``waist_m`` that a circular aperture of diameter ``aperture_m`` passes."""
    a = 0.5 * aperture_m
    return float(1.0 - np.exp(-2.0 * a * a / (waist_m * waist_m)))


def optimal_waist_m(aperture_m: float) -> float:
    """Klein & Degnan's waist for a circular aperture of diameter ``aperture_m``: ``a / 1.12`` [m]."""
    return 0.5 * aperture_m / KLEIN_DEGNAN_RATIO


def collected_fraction(range_m, waist_m: float, wavelength_m: float, rx_aperture_m, jitter_rad: float = 0.0, bias_rad: float = 0.0):
    """The share of the transmitted power a receiver aperture collects, pointing errors averaged (see the module notes).

    Args:
        range_m: slant range [m] (array).
        waist_m: beam waist at the transmitter [m].
        wavelength_m: wavelength [m].
        rx_aperture_m: receiver aperture diameter [m].
        jitter_rad: rms pointing jitter per axis [rad].
        bias_rad: constant pointing error [rad].
    """
    L = np.asarray(range_m, float)
    w = beam_radius_m(L, waist_m, wavelength_m)
    W2 = w * w + 4.0 * (jitter_rad * L) ** 2
    a_r = 0.5 * np.asarray(rx_aperture_m, float)
    b = bias_rad * L
    return (1.0 - np.exp(-2.0 * a_r * a_r / W2)) * np.exp(-2.0 * b * b / W2)
