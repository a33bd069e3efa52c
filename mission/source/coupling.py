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

import functools
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..cache import cached_arrays

__all__ = [
    "FocusedMode",
    "Coupling",
    "WorldCoupling",
    "AberrationTable",
    "aberrated_overlap",
    "aberration_phase",
    "aberration_table",
    "image_waist",
    "mode_overlap",
    "tilt_overlap",
]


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


def _gaussian_terms(consts: tuple[float, float, float, float], z_um: float) -> tuple[float, float, float, float, float]:
    """The Gaussian overlap's axial terms at lens separation ``z_um``, in plain floats (the hot path).

    ``consts = (k/2, z1, beta, axial0)`` (:attr:`Coupling._scalar_constants`); with ``d = z - axial0``,
    ``a1 = k (z1 + i d) / (2 (d^2 + z1^2)) = re + i im`` and ``s = a1 + beta``. Returns ``(amplitude,
    kappa, im, Re s, |s|^2)``: the efficiency on axis and its lateral decay rate, and what the tilt
    terms need.
    """
    half_k, z1, beta, axial0 = consts
    d = z_um - axial0
    den = d * d + z1 * z1
    re, im = half_k * z1 / den, half_k * d / den
    sr = re + beta
    s2 = sr * sr + im * im
    return 4.0 * re * beta / s2, 2.0 * beta * (re * sr + im * im) / s2, im, sr, s2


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
        amplitude, kappa, _, _, _ = _gaussian_terms(self._scalar_constants, z_um)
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
            bounds=(guess - span, guess + span),
            method="bounded",
            options={"xatol": 1e-6},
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


# --- the world's coupling: tilt and lens aberration (issue 22, item 2) -----------------------------
#
# Every controller's model of the coupling is the Gaussian overlap above. The world's coupling is
# richer: the focused beam meets the fibre mode at an angle (tilt), and the coupling lens is not
# perfect (spherical aberration, astigmatism), so the focal field is not the Gaussian the models
# assume. See design/onboard_knowledge.md.


def tilt_overlap(waist1_um: float, waist2_um: float, axial_um, x_um, y_um, tilt_x_rad, tilt_y_rad, wavelength_um: float) -> np.ndarray:
    """Power coupling between two fundamental Gaussian modes with axial, lateral *and angular* offsets.

    Beam 1 (waist ``waist1_um``, its waist ``axial_um`` before beam 2's waist plane) crosses beam
    2's waist plane at ``(x, y)`` travelling at angles ``(tilt_x, tilt_y)`` to beam 2's axis. The
    overlap integral of ``E1 = exp(-a1 (rho - r)^2 + i k theta.(rho - r))`` with ``E2 = exp(-a2 rho^2)``
    (``a = i k / (2 q)``, as :func:`mode_overlap`) is a Gaussian integral with the closed form

        eta = A exp(-2 Re(a1 a2* / s) r^2 + 2 k Im(a2* / s) theta.r - (k^2 / 2) Re(1 / s) theta^2),
        s = a1 + a2*, A = [2 sqrt(Re a1 Re a2) / |s|]^2,

    the Joyce & DeLoach (Appl. Opt. 23, 4187 (1984), eq. 7) result for tilted Gaussian beams. At a
    common waist plane (``axial_um = 0``) it reduces to the textbook tilt loss
    ``A exp(-2 pi^2 theta^2 w1^2 w2^2 / (lambda^2 (w1^2 + w2^2)))``; for matched waists
    ``exp(-(pi w theta / lambda)^2)`` (D. Marcuse, Bell Syst. Tech. J. 56, 703 (1977), eq. 38).
    With no tilt it is :func:`mode_overlap`. A tilt cannot be undone by translating the fibre: the
    best lateral position only trades a part of the loss when the waists do not coincide.
    """
    k = 2 * np.pi / wavelength_um
    d = np.asarray(axial_um, dtype=float)
    x, y = np.asarray(x_um, dtype=float), np.asarray(y_um, dtype=float)
    tx, ty = np.asarray(tilt_x_rad, dtype=float), np.asarray(tilt_y_rad, dtype=float)
    z1 = np.pi * waist1_um**2 / wavelength_um
    z2 = np.pi * waist2_um**2 / wavelength_um
    a1 = 1j * k / (2 * (d + 1j * z1))
    a2c = np.conj(1j * k / (2 * (1j * z2)))
    s = a1 + a2c
    amplitude = (2 * np.sqrt(a1.real * a2c.real) / np.abs(s)) ** 2
    exponent = -2 * (a1 * a2c / s).real * (x * x + y * y) + 2 * k * (a2c / s).imag * (tx * x + ty * y) - 0.5 * k * k * (1 / s).real * (tx * tx + ty * ty)
    return amplitude * np.exp(exponent)


def aberration_phase(ux, uy, spherical_waves: float, astigmatism_waves: float):
    """The coupling lens's wavefront error [rad] at normalised pupil coordinates ``(ux, uy)``.

    ``u = 1`` is the beam's 1/e^2 intensity radius in the lens (for a beam focused to its waist,
    the pupil maps linearly onto the transverse wavevector, ``u = q w / 2``). Seidel terms in waves
    at ``u = 1`` (Born & Wolf, *Principles of Optics*, 7th ed., sec. 9.2): primary spherical
    aberration ``W040 u^4`` and astigmatism ``W22 (ux^2 - uy^2)`` (balanced: its two line foci
    either side of the paraxial focus).
    """
    u2 = ux * ux + uy * uy
    return 2 * np.pi * (spherical_waves * u2 * u2 + astigmatism_waves * (ux * ux - uy * uy))


def aberrated_overlap(
    waist1_um: float,
    waist2_um: float,
    axial_um,
    x_um,
    y_um,
    wavelength_um: float,
    spherical_waves: float = 0.0,
    astigmatism_waves: float = 0.0,
    grid: int = 96,
    span: float = 6.0,
) -> np.ndarray:
    """The coupling of an aberrated beam 1 into Gaussian mode 2, by numerical overlap in k-space.

    Beam 1's angular spectrum ``exp(-q^2 w1^2 / 4)`` carries the lens's phase
    (:func:`aberration_phase`) and the paraxial propagation ``exp(-i d q^2 / (2 k))`` over the axial
    offset ``d``; beam 2's is ``exp(-q^2 w2^2 / 4)``. By Parseval the overlap is

        eta(x, y, d) = |sum_q E1(q) E2(q) exp(i q.r)|^2 / (sum |E1|^2 sum |E2|^2)

    on a square grid of ``grid`` points per axis over ``|q| <= span * 2 / w1`` (the trapezoid rule,
    exact up to aliasing of copies ~ 2 pi / dq away: for Gaussians, negligible). With no aberration it
    reproduces :func:`mode_overlap` (to 1e-12 at the default grid; tests/test_onboard_coupling.py).

    ``axial_um`` is a scalar or 1-D array; ``x_um``, ``y_um`` 1-D arrays: the result is
    ``(len(axial), len(x), len(y))`` (a scalar axial gives ``(len(x), len(y))``).
    """
    k = 2 * np.pi / wavelength_um
    qmax = span * 2.0 / min(waist1_um, waist2_um)
    q = np.linspace(-qmax, qmax, grid)
    qx, qy = np.meshgrid(q, q, indexing="ij")
    q2 = qx * qx + qy * qy
    e1 = np.exp(-q2 * waist1_um**2 / 4)
    e2 = np.exp(-q2 * waist2_um**2 / 4)
    norm = np.sqrt(np.sum(e1 * e1) * np.sum(e2 * e2))
    phase = aberration_phase(qx * waist1_um / 2, qy * waist1_um / 2, spherical_waves, astigmatism_waves)
    base = e1 * e2 * np.exp(1j * phase) / norm
    xs, ys = np.atleast_1d(np.asarray(x_um, dtype=float)), np.atleast_1d(np.asarray(y_um, dtype=float))
    ex = np.exp(1j * np.outer(xs, q))  # (nx, nq)
    ey = np.exp(1j * np.outer(q, ys))  # (nq, ny)
    ds = np.atleast_1d(np.asarray(axial_um, dtype=float))
    out = np.empty((ds.size, xs.size, ys.size))
    for i, d in enumerate(ds):
        g = base * np.exp(-1j * d * q2 / (2 * k))
        out[i] = np.abs(ex @ g @ ey) ** 2
    return out[0] if np.ndim(axial_um) == 0 else out


@dataclass(frozen=True)
class AberrationTable:
    """The aberrated overlap relative to the Gaussian one, tabulated for the engine's hot path.

    ``ratio[i, j, l]`` = :func:`aberrated_overlap` / :func:`mode_overlap` at axial offset
    ``d_i``, lateral ``(x_j, y_l)``; :meth:`ratio_scalar` interpolates it trilinearly in plain
    floats (a few microseconds) and holds the edge value outside the grid, where the Gaussian
    factor is already negligible (the lateral grid spans 3x the coupling's 1/e^2 radius).
    """

    d_um: tuple[float, float, int]  # first, step, count
    xy_um: tuple[float, float, int]
    values: tuple[float, ...]  # flattened (d, x, y), C order

    @classmethod
    def build(
        cls,
        waist1_um: float,
        waist2_um: float,
        wavelength_um: float,
        spherical_waves: float,
        astigmatism_waves: float,
        d_half_um: float = 5000.0,
        d_step_um: float = 125.0,
        xy_half_um: float | None = None,
        xy_step_um: float = 2.5,
    ) -> AberrationTable:
        """Tabulate over ``|d| <= d_half_um`` and ``|x|, |y| <= xy_half_um`` (default: 3x the 1/e^2 lateral radius)."""
        w = max(waist1_um, waist2_um)
        half = 3.0 * math.sqrt(2.0) * w if xy_half_um is None else xy_half_um
        nd, n_half = int(round(2 * d_half_um / d_step_um)) + 1, int(round(half / xy_step_um))
        ds = np.linspace(-d_half_um, d_half_um, nd)
        pos = np.arange(n_half + 1) * xy_step_um
        xy = np.concatenate([-pos[:0:-1], pos])
        # Both Seidel terms are even in qx and in qy, so the overlap is even in x and in y: one quadrant.
        quad = aberrated_overlap(waist1_um, waist2_um, ds, pos, pos, wavelength_um, spherical_waves, astigmatism_waves)
        full_x = np.concatenate([quad[:, :0:-1, :], quad], axis=1)
        num = np.concatenate([full_x[:, :, :0:-1], full_x], axis=2)
        den = mode_overlap(waist1_um, waist2_um, ds[:, None, None], np.hypot(xy[None, :, None], xy[None, None, :]), wavelength_um)
        ratio = np.where(den > 1e-12, num / np.maximum(den, 1e-300), 1.0)
        ratio = np.clip(ratio, 0.0, 10.0)
        return cls((float(ds[0]), float(ds[1] - ds[0]), nd), (float(xy[0]), float(xy_step_um), int(xy.size)), tuple(ratio.ravel().tolist()))

    def ratio_scalar(self, d_um: float, x_um: float, y_um: float) -> float:
        """The tabulated ratio at one point (trilinear; edge values outside the grid)."""
        d0, dd, nd = self.d_um
        x0, dx, nx = self.xy_um
        v = self.values
        f = (d_um - d0) / dd
        i = 0 if f <= 0.0 else (nd - 2 if f >= nd - 1 else int(f))
        fi = 0.0 if f <= 0.0 else (1.0 if f >= nd - 1 else f - i)
        f = (x_um - x0) / dx
        j = 0 if f <= 0.0 else (nx - 2 if f >= nx - 1 else int(f))
        fj = 0.0 if f <= 0.0 else (1.0 if f >= nx - 1 else f - j)
        f = (y_um - x0) / dx
        m = 0 if f <= 0.0 else (nx - 2 if f >= nx - 1 else int(f))
        fm = 0.0 if f <= 0.0 else (1.0 if f >= nx - 1 else f - m)
        b = (i * nx + j) * nx + m
        c00 = v[b] + (v[b + 1] - v[b]) * fm
        c01 = v[b + nx] + (v[b + nx + 1] - v[b + nx]) * fm
        b += nx * nx
        c10 = v[b] + (v[b + 1] - v[b]) * fm
        c11 = v[b + nx] + (v[b + nx + 1] - v[b + nx]) * fm
        c0 = c00 + (c01 - c00) * fj
        return c0 + (c10 + (c11 - c10) * fj - c0) * fi


@functools.lru_cache(maxsize=8)
def aberration_table(waist1_um: float, waist2_um: float, wavelength_um: float, spherical_waves: float, astigmatism_waves: float) -> AberrationTable:
    """:meth:`AberrationTable.build`, once per process and optics (~0.1 s; kept in the disk cache, :mod:`mission.cache`)."""
    args = (waist1_um, waist2_um, wavelength_um, spherical_waves, astigmatism_waves)

    def build() -> dict[str, np.ndarray]:
        t = AberrationTable.build(*args)
        return {"d": np.array(t.d_um), "xy": np.array(t.xy_um), "values": np.array(t.values)}

    z = cached_arrays("aberration", repr(args), (__name__,), build)
    (d0, dd, nd), (x0, dx, nx) = z["d"].tolist(), z["xy"].tolist()
    return AberrationTable((d0, dd, int(nd)), (x0, dx, int(nx)), tuple(z["values"].tolist()))


@dataclass(frozen=True)
class WorldCoupling:
    """The bench's true coupling: the Gaussian overlap with tilt and the lens's aberration.

    Attributes:
        gaussian: the ideal bench (:class:`Coupling`): what every controller's model assumes.
        spherical_waves, astigmatism_waves: the coupling lens's aberration (:func:`aberration_phase`).

    The tilt is state (it moves with the bench's temperature and the mount), passed to each call.
    The combined efficiency is ``tilt_overlap(...) * ratio(...)``: exact when either the tilt or the
    aberration is zero; for both, the aberration's relative effect is taken at the untilted position
    (first order in the tilt, whose own loss is a few per cent at most; design/onboard_knowledge.md).
    With neither, :meth:`efficiency_scalar` is the Gaussian one to rounding (the engine's results do
    not change).
    """

    gaussian: Coupling
    spherical_waves: float = 0.0
    astigmatism_waves: float = 0.0

    @property
    def aberrated(self) -> bool:
        return self.spherical_waves != 0.0 or self.astigmatism_waves != 0.0

    @cached_property
    def table(self) -> AberrationTable | None:
        if not self.aberrated:
            return None
        w1, w2 = self.gaussian.waists_um
        return aberration_table(w1, w2, self.gaussian._lam_um, self.spherical_waves, self.astigmatism_waves)

    @cached_property
    def _consts(self) -> tuple[float, float, float, float]:
        return self.gaussian._scalar_constants

    def efficiency_scalar(self, x_um: float, y_um: float, z_um: float, tilt_x_rad: float = 0.0, tilt_y_rad: float = 0.0) -> float:
        """The true coupling at lateral offset (x, y), lens separation z and tilt (plain floats)."""
        if tilt_x_rad == 0.0 and tilt_y_rad == 0.0:
            eta = self.gaussian.efficiency_scalar(x_um, y_um, z_um)
        else:
            half_k, _, beta, _ = self._consts
            amplitude, kappa, im, sr, s2 = _gaussian_terms(self._consts, z_um)
            k = 2.0 * half_k
            cross = -2.0 * k * beta * im / s2  # 2 k Im(a2* / s)
            tilt2 = tilt_x_rad * tilt_x_rad + tilt_y_rad * tilt_y_rad
            eta = amplitude * math.exp(-kappa * (x_um * x_um + y_um * y_um) + cross * (tilt_x_rad * x_um + tilt_y_rad * y_um) - 0.5 * k * k * sr / s2 * tilt2)
        table = self.table
        if table is None:
            return eta
        return eta * table.ratio_scalar(z_um - self._consts[3], x_um, y_um)

    def efficiency(self, x_um, y_um, z_um, tilt_x_rad: float = 0.0, tilt_y_rad: float = 0.0) -> np.ndarray:
        """:meth:`efficiency_scalar` over arrays (broadcast)."""
        f = np.vectorize(lambda x, y, z: self.efficiency_scalar(float(x), float(y), float(z), tilt_x_rad, tilt_y_rad))
        return np.asarray(f(x_um, y_um, z_um), dtype=float)

    @cached_property
    def nominal_optimum(self) -> tuple[float, float, float, float]:
        """:meth:`optimum` without tilt (cached): ``(x, y, z, efficiency)``."""
        return self.optimum()

    def optimum(self, tilt_x_rad: float = 0.0, tilt_y_rad: float = 0.0) -> tuple[float, float, float, float]:
        """``(x, y, z, efficiency)`` of peak coupling, maximised numerically (Nelder-Mead from the Gaussian optimum).

        The tilt is taken to the nearest 10 urad (its loss changes by < 1e-4 over that at the
        tilts of the shipped scenarios, <= 5 mrad) and the last answers are kept: a mission asks
        once per window and per recalibration record, mostly at tilts it has seen.
        """
        return _world_optimum(self, round(float(tilt_x_rad), 5), round(float(tilt_y_rad), 5))

    def _optimum(self, tilt_x_rad: float, tilt_y_rad: float) -> tuple[float, float, float, float]:
        g = self.gaussian
        if not self.aberrated and tilt_x_rad == 0.0 and tilt_y_rad == 0.0:
            return 0.0, 0.0, g.optimum_z_um, g.peak_efficiency
        from scipy.optimize import minimize  # lazily, as Coupling.optimum_z_um

        zs = 0.1 * math.pi * max(g.waists_um) ** 2 / g._lam_um  # z in units of a tenth of a Rayleigh range
        z0 = g.optimum_z_um

        def neg(p):
            return -self.efficiency_scalar(float(p[0]), float(p[1]), z0 + float(p[2]) * zs, tilt_x_rad, tilt_y_rad)

        best = None
        if tilt_x_rad == 0.0 and tilt_y_rad == 0.0:  # the nominal optimum (once): three starts along z
            starts = [(0.0, 0.0, 0.0), (0.0, 0.0, 3.0), (0.0, 0.0, -3.0)]
        else:  # a tilt of a few mrad moves it little: one start from the nominal one
            x0, y0, zn, _ = self.nominal_optimum
            starts = [(x0, y0, (zn - z0) / zs)]
        for start in starts:
            res = minimize(neg, np.array(start), method="Nelder-Mead", options={"xatol": 1e-4, "fatol": 1e-12, "maxiter": 2000})
            if best is None or res.fun < best.fun:
                best = res
        assert best is not None
        x, y, u = (float(v) for v in best.x)
        return x, y, z0 + u * zs, float(-best.fun)


@functools.lru_cache(maxsize=256)
def _world_optimum(world: WorldCoupling, tilt_x_rad: float, tilt_y_rad: float) -> tuple[float, float, float, float]:
    return world._optimum(tilt_x_rad, tilt_y_rad)
