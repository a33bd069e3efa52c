"""Plane-wave model of the type-0 PPLN photon-pair source (paper, Supplementary Note 1).

5 % MgO-doped congruent LiNbO3, e -> e + e, first-order quasi-phase matching, CW
monochromatic pump. Everything here is pure physics (numpy/scipy only) and vectorised over
temperature arrays where that makes sense.

Conventions: wavelengths in nm (Sellmeier internally in um), temperatures in degC,
wave-vector mismatch in rad/m, angular frequencies in rad/s. The signal is the shorter
wavelength of a pair. The frequency detuning Omega is measured from degeneracy,
omega_s = omega_p/2 + Omega, omega_i = omega_p/2 - Omega.

Sources of the equations:
    Sellmeier: O. Gayer et al., Appl. Phys. B 91, 343 (2008), Eq. (3) and Table 1 (5 % MgO:CLN, n_e).
    Thermal expansion of the poling period: the alpha, beta given in DESIGN.md ("The source").
    Collinear mismatch and sinc phase-matching function: standard low-gain SPDC with a
    monochromatic pump, e.g. R. W. Boyd, Nonlinear Optics, 3rd ed., Sec. 2.2 and 2.9.
    Focused pump and Gaussian collection modes: R. S. Bennink, Phys. Rev. A 81, 053805 (2010),
    the overlap of the pump with the two collected modes over the crystal (its Eqs. 8-12 for
    collinear emission without walk-off); G. D. Boyd & D. A. Kleinman, J. Appl. Phys. 39,
    3597 (1968), for the focusing function's form (``1 / (1 + i xi u)``) when the three
    focusing parameters are equal.

Focused collection. With the pump and the collected signal and idler modes Gaussian
(1/e^2 intensity radii ``w_p, w_s, w_i`` at the crystal's centre, Rayleigh ranges
``z_j = k_j w_j^2 / 2`` in the crystal, focusing parameters ``xi_j = L / (2 z_j) = L / (k_j
w_j^2)``), the transverse overlap of ``E_p E_s* E_i*`` at depth ``z = u L/2`` is ``pi / P(u)``
with

    P(u) = (1 - i xi_s u)(1 - i xi_i u) / w_p^2 + (1 + i xi_p u)(1 - i xi_i u) / w_s^2
           + (1 + i xi_p u)(1 - i xi_s u) / w_i^2,

and the amplitude into the fibres is ``G(x) = (1/2) int_{-1}^{1} exp(i x u) S / P(u) du`` with
``x = Delta k L / 2`` and ``S = sum 1/w_j^2``. Loose focusing (all ``xi -> 0``): ``P -> S``,
``G -> sinc(x)``, the plane-wave amplitude. Equal ``xi`` (w_p^2 = w_s^2 / 2 at degeneracy):
``S / P = 1 / (1 - i xi u)``, Boyd & Kleinman's form. The spectral density becomes ``|G|^2``
in place of ``sinc^2``, so the spectrum, the brightness and the temperature acceptance all
follow the geometry. The Rayleigh ranges are taken at the degenerate and pump wavelengths
(their spread over the spectrum, k_s varying by a few per cent, is neglected).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..cache import cached_arrays
from ..constants import SPEED_OF_LIGHT_M_PER_S

# Gayer et al. 2008, Table 1, 5 % MgO:CLN, extraordinary index.
_GAYER_A = (5.756, 0.0983, 0.2020, 189.32, 12.52, 1.32e-2)
_GAYER_B = (2.860e-6, 4.700e-8, 6.113e-8, 1.516e-4)

# Temperature range of the precomputed brightness table; outside it brightness_rel falls
# back to direct quadrature (same numbers, slower).
TABLE_RANGE_C = (-20.0, 120.0)
TABLE_STEP_K = 0.05

# Samples per sinc zero spacing at the window edge (where the oscillation is fastest).
_SAMPLES_PER_ZERO = 16


def n_e_gayer(wavelength_um: ArrayLike, temperature_C: ArrayLike) -> NDArray:
    """Extraordinary index of 5 % MgO:CLN, temperature-dependent Sellmeier.

    n_e^2 = a1 + b1 f + (a2 + b2 f)/(lam^2 - (a3 + b3 f)^2) + (a4 + b4 f)/(lam^2 - a5^2) - a6 lam^2,
    f = (T - 24.5)(T + 570.82). Source: Gayer et al., Appl. Phys. B 91, 343 (2008), Eq. (3), Table 1.

    Args:
        wavelength_um: vacuum wavelength in micrometres (broadcasts with temperature_C).
        temperature_C: crystal temperature in degC.

    Returns:
        The extraordinary refractive index (dimensionless).
    """
    lam2 = np.asarray(wavelength_um, dtype=float) ** 2
    t = np.asarray(temperature_C, dtype=float)
    a1, a2, a3, a4, a5, a6 = _GAYER_A
    b1, b2, b3, b4 = _GAYER_B
    f = (t - 24.5) * (t + 570.82)
    n2 = a1 + b1 * f + (a2 + b2 * f) / (lam2 - (a3 + b3 * f) ** 2) + (a4 + b4 * f) / (lam2 - a5**2) - a6 * lam2
    return np.sqrt(n2)


def _sinc(x: NDArray) -> NDArray:
    """Unnormalised sinc, sin(x)/x (numpy's sinc is sin(pi x)/(pi x))."""
    return np.sinc(x / np.pi)


@dataclass(frozen=True)
class Crystal:
    """A periodically poled MgO:LiNbO3 crystal pumped by a CW monochromatic laser.

    Attributes:
        length_m: crystal length L.
        period_um: poling period at period_ref_C.
        period_ref_C: temperature at which period_um holds.
        alpha_per_K, beta_per_K2: thermal expansion of the poling period (DESIGN.md).
        pump_nm: vacuum pump wavelength; degeneracy is at 2 * pump_nm.
        filter_fwhm_nm: full width of an optional rectangular band-pass filter centred on
            the degenerate wavelength, applied to the brightness only (None: no filter).
        filter_counts: "singles" (each photon in the band counts; what a single detector
            sees) or "pairs" (both photons of a pair must be in the band; coincidences).
        window_signal_min_nm: short-wavelength edge of the spectral window; the window is
            symmetric in frequency about degeneracy, so its long edge is the conjugate idler
            wavelength (1200 nm -> 2188.2 nm). It holds the collinear lobes up to ~170 degC.
        pump_waist_um, signal_waist_um, idler_waist_um: 1/e^2 intensity radii of the pump and
            of the two collected (fibre) modes at the crystal's centre [um]; None for all three
            is the plane-wave limit (see the module docstring).
    """

    length_m: float = 0.010
    period_um: float = 19.388
    period_ref_C: float = 25.0
    alpha_per_K: float = 1.54e-5
    beta_per_K2: float = 5.3e-9
    pump_nm: float = 775.0
    filter_fwhm_nm: float | None = None
    filter_counts: str = "singles"
    window_signal_min_nm: float = 1200.0
    pump_waist_um: float | None = None
    signal_waist_um: float | None = None
    idler_waist_um: float | None = None

    def __post_init__(self) -> None:
        waists = (self.pump_waist_um, self.signal_waist_um, self.idler_waist_um)
        if any(w is None for w in waists) and not all(w is None for w in waists):
            raise ValueError("pump_waist_um, signal_waist_um and idler_waist_um: give all three or none")
        if any(w is not None and not w > 0 for w in waists):
            raise ValueError(f"waists must be positive, got {waists}")
        if self.filter_counts not in ("singles", "pairs"):
            raise ValueError(f"filter_counts must be 'singles' or 'pairs', got {self.filter_counts!r}")
        if self.filter_fwhm_nm is not None and not self.filter_fwhm_nm > 0:
            raise ValueError(f"filter_fwhm_nm must be positive or None, got {self.filter_fwhm_nm}")
        if not self.window_signal_min_nm < 2 * self.pump_nm:
            raise ValueError("window_signal_min_nm must lie below the degenerate wavelength")

    # ----------------------------------------------------------------- basic optics
    @property
    def degenerate_nm(self) -> float:
        """Degenerate signal/idler wavelength, 2 * pump_nm."""
        return 2.0 * self.pump_nm

    @property
    def omega_degenerate_rad_s(self) -> float:
        """Degenerate angular frequency omega_p / 2."""
        return np.pi * SPEED_OF_LIGHT_M_PER_S / (self.pump_nm * 1e-9)

    @property
    def window_detuning_rad_s(self) -> float:
        """Half-width of the spectral window in detuning Omega."""
        w = 2 * np.pi * SPEED_OF_LIGHT_M_PER_S / (self.window_signal_min_nm * 1e-9)
        return w - self.omega_degenerate_rad_s

    def n_e(self, wavelength_nm: ArrayLike, temperature_C: ArrayLike) -> NDArray:
        """Extraordinary index at wavelength_nm and temperature_C (Gayer et al. 2008)."""
        return n_e_gayer(np.asarray(wavelength_nm, dtype=float) * 1e-3, temperature_C)

    def wavenumber_per_m(self, wavelength_nm: ArrayLike, temperature_C: ArrayLike) -> NDArray:
        """Wave number in the crystal, k = 2 pi n_e(lam, T) / lam, in rad/m."""
        lam_m = np.asarray(wavelength_nm, dtype=float) * 1e-9
        return 2 * np.pi * self.n_e(wavelength_nm, temperature_C) / lam_m

    def poling_period_um(self, temperature_C: ArrayLike) -> NDArray:
        """Poling period with thermal expansion, Lambda0 (1 + alpha dT + beta dT^2) (DESIGN.md)."""
        dt = np.asarray(temperature_C, dtype=float) - self.period_ref_C
        return self.period_um * (1 + self.alpha_per_K * dt + self.beta_per_K2 * dt**2)

    def grating_per_m(self, temperature_C: ArrayLike) -> NDArray:
        """First-order QPM grating vector K = 2 pi / Lambda(T), in rad/m."""
        return 2 * np.pi / (self.poling_period_um(temperature_C) * 1e-6)

    # ----------------------------------------------------------------- focusing
    @property
    def focused(self) -> bool:
        """Whether the collection geometry is given (else the plane-wave limit)."""
        return self.pump_waist_um is not None

    def focusing_parameters(self) -> tuple[float, float, float]:
        """``(xi_p, xi_s, xi_i) = L / (k_j w_j^2)`` at the degenerate and pump wavelengths (0 unfocused)."""
        if not self.focused:
            return (0.0, 0.0, 0.0)
        t = self.period_ref_C
        k_p = float(self.wavenumber_per_m(self.pump_nm, t))
        k_s = float(self.wavenumber_per_m(self.degenerate_nm, t))
        w = [float(v) * 1e-6 for v in (self.pump_waist_um, self.signal_waist_um, self.idler_waist_um)]  # type: ignore[arg-type]
        return (self.length_m / (k_p * w[0] ** 2), self.length_m / (k_s * w[1] ** 2), self.length_m / (k_s * w[2] ** 2))

    def _overlap_weight(self, u: NDArray) -> NDArray:
        """``S / P(u)`` of the module docstring at depths ``u`` in [-1, 1] (complex)."""
        xp, xs, xi = self.focusing_parameters()
        wp, ws, wi = (float(v) for v in (self.pump_waist_um, self.signal_waist_um, self.idler_waist_um))  # type: ignore[arg-type]
        ap, as_, ai = 1 / wp**2, 1 / ws**2, 1 / wi**2
        p = (1 - 1j * xs * u) * (1 - 1j * xi * u) * ap + (1 + 1j * xp * u) * (1 - 1j * xi * u) * as_ + (1 + 1j * xp * u) * (1 - 1j * xs * u) * ai
        return (ap + as_ + ai) / p

    def focused_amplitude(self, x: ArrayLike) -> NDArray:
        """``G(x) = (1/2) int_{-1}^{1} exp(i x u) S / P(u) du`` (complex). Plane wave: ``sinc(x)``.

        ``x = Delta k L / 2``. Bounded work at any ``x``:

        * ``|x| <= _ASYMPTOTIC_X`` or closer than :meth:`_asymptotic_from_x` (the pole of ``S / P`` is
          near the real axis): Gauss-Legendre quadrature. ``max|x| + 64`` nodes resolve the oscillation
          to rounding; one rule up to :data:`_SINGLE_RULE_NODES` nodes, beyond that panels of 32 nodes,
          each spanning < 12 rad of ``x u`` (memory and time linear in ``|x|``; a single rule of
          ``n`` nodes costs ``n^2`` memory in numpy's ``leggauss``: 270 GB at ``|x| = 2e5``);
        * far from phase matching: the endpoint asymptotic series (repeated integration by
          parts; Bleistein & Handelsman, *Asymptotic Expansions of Integrals*, 1986, Sec. 3.1),
          ``G ~ (1/2) sum_k (-1)^k [exp(i x u) f^(k)(u)]_{-1}^{1} / (i x)^(k+1)`` with
          ``f = S / P``, :data:`_ASYMPTOTIC_TERMS` terms. ``f`` is analytic on the segment (``P`` has
          no real zero: the transverse overlap of three Gaussian modes never vanishes), so what the
          series leaves out is ``O(exp(-|x| d))``, ``d`` the distance of the nearest pole of ``f``
          from the segment; the switch keeps ``|x| d >= 40`` (< 1e-13 of ``|G|``; tested against
          the quadrature).
        """
        xa = np.asarray(x, dtype=float)
        if not self.focused:
            return _sinc(xa).astype(complex)
        flat = xa.reshape(-1)
        out = np.empty(flat.shape, dtype=complex)
        far = np.abs(flat) > self._asymptotic_from_x()
        if np.any(far):
            out[far] = self._asymptotic_amplitude(flat[far])
        near = flat[~far]
        if near.size:
            n = int(np.max(np.abs(near), initial=0.0)) + 64
            u, w = _quadrature_nodes(n)
            weight = self._overlap_weight(u) * w * 0.5
            chunk = max(1, 4_000_000 // u.size)
            vals = np.empty(near.shape, dtype=complex)
            for s0 in range(0, near.size, chunk):
                vals[s0 : s0 + chunk] = np.exp(1j * np.outer(near[s0 : s0 + chunk], u)) @ weight
            out[~far] = vals
        return out.reshape(xa.shape)

    def _overlap_polynomial(self) -> tuple[complex, complex, complex]:
        """``P(u) = c0 + c1 u + c2 u^2`` (the module docstring's ``P`` multiplied out): ``(c0, c1, c2)``."""
        xp, xs, xi = self.focusing_parameters()
        wp, ws, wi = (float(v) for v in (self.pump_waist_um, self.signal_waist_um, self.idler_waist_um))  # type: ignore[arg-type]
        ap, as_, ai = 1 / wp**2, 1 / ws**2, 1 / wi**2
        c1 = -1j * ap * (xs + xi) + 1j * as_ * (xp - xi) + 1j * ai * (xp - xs)
        c2 = -ap * xs * xi + as_ * xp * xi + ai * xp * xs
        return complex(ap + as_ + ai), complex(c1), complex(c2)

    def _asymptotic_from_x(self) -> float:
        """``|x|`` beyond which :meth:`focused_amplitude` uses the endpoint series: ``max(_ASYMPTOTIC_X, 40 / d)``."""
        c0, c1, c2 = self._overlap_polynomial()
        poles = np.roots([c2, c1, c0]) if abs(c2) > 1e-12 * abs(c0) else np.array([-c0 / c1]) if c1 else np.array([])
        d = min((abs(p.imag) if -1 <= p.real <= 1 else min(abs(p - 1), abs(p + 1)) for p in poles), default=np.inf)
        return max(_ASYMPTOTIC_X, 40.0 / d) if d > 0 else np.inf

    def _asymptotic_amplitude(self, x: NDArray) -> NDArray:
        """The endpoint series of :meth:`focused_amplitude` at ``x`` (``|x|`` beyond :meth:`_asymptotic_from_x`)."""
        c0, c1, c2 = self._overlap_polynomial()
        y = 1.0 / (1j * x)
        total = np.zeros(x.shape, dtype=complex)
        for u0, sign in ((1.0, 1.0), (-1.0, -1.0)):
            # Taylor coefficients of 1/P about u0: P(u0 + h) = p0 + p1 h + c2 h^2, b_k = -(p1 b_{k-1} + c2 b_{k-2}) / p0.
            p0, p1 = c0 + c1 * u0 + c2 * u0 * u0, c1 + 2 * c2 * u0
            b = [1 / p0, -p1 / p0**2]
            for _ in range(2, _ASYMPTOTIC_TERMS):
                b.append(-(p1 * b[-1] + c2 * b[-2]) / p0)
            # (-1)^k f^(k)(u0) = (-1)^k S k! b_k; the series in y = 1/(i x) by Horner's rule.
            coef = [(-1) ** k * c0 * math.factorial(k) * bk for k, bk in enumerate(b)]
            poly = np.zeros(x.shape, dtype=complex)
            for ck in reversed(coef):
                poly = poly * y + ck
            total += sign * np.exp(1j * x * u0) * poly * y
        return 0.5 * total

    def fibre_rate_scale(self) -> float:
        """Pairs into the two fibres at peak brightness, up to a constant that is the same for every geometry.

        The amplitude into the modes is ``(2/pi)^(3/2) pi L G(x) / (w_p w_s w_i S)`` (the
        modes normalised to unit power), so the rate is ``B_max / (w_p w_s w_i S)^2`` times
        constants of the crystal and the pump (d_eff, L, P; Bennink 2010, Eq. 12). In um^-2 x rad/s.
        """
        if not self.focused:
            return 0.0  # infinitely wide modes collect nothing into single-mode fibres
        w = [float(v) for v in (self.pump_waist_um, self.signal_waist_um, self.idler_waist_um)]  # type: ignore[arg-type]
        s = sum(1.0 / v**2 for v in w)
        return _brightness_peak(self)[1] / (w[0] * w[1] * w[2] * s) ** 2

    def optimally_focused(self, xi: float = 2.84) -> Crystal:
        """The same crystal with equal focusing ``xi`` for pump, signal and idler.

        2.84 is Boyd & Kleinman's optimum (1968), which Bennink (2010) finds for the pair
        spectral density into single modes as well (``tests/source/test_crystal.py`` checks it).
        """
        import dataclasses

        t = self.period_ref_C
        k_p = float(self.wavenumber_per_m(self.pump_nm, t))
        k_s = float(self.wavenumber_per_m(self.degenerate_nm, t))
        w_s = math.sqrt(self.length_m / (k_s * xi)) * 1e6
        w_p = math.sqrt(self.length_m / (k_p * xi)) * 1e6
        return dataclasses.replace(self, pump_waist_um=w_p, signal_waist_um=w_s, idler_waist_um=w_s)

    def _phase_matching_density(self, x: NDArray) -> NDArray:
        """``|G(x)|^2``: sinc^2 in the plane-wave limit, else a spline through a table of ``|G|^2``."""
        if not self.focused:
            return _sinc(x) ** 2
        spline, x_max = _focus_table(self)
        inside = np.abs(x) <= x_max
        if np.all(inside):
            return spline(x)
        x = np.broadcast_to(x, inside.shape)
        out = spline(np.clip(x, -x_max, x_max))
        out[~inside] = np.abs(self.focused_amplitude(x[~inside])) ** 2  # only the points off the table
        return out

    # ----------------------------------------------------------------- phase matching
    def delta_k_per_m(self, signal_nm: ArrayLike, temperature_C: ArrayLike) -> NDArray:
        """Collinear mismatch Delta k = k_p - k_s - k_i - 2 pi / Lambda(T), in rad/m.

        The idler follows from energy conservation, 1/lam_i = 1/lam_p - 1/lam_s.
        """
        lam_s = np.asarray(signal_nm, dtype=float)
        lam_i = 1.0 / (1.0 / self.pump_nm - 1.0 / lam_s)
        return (
            self.wavenumber_per_m(self.pump_nm, temperature_C)
            - self.wavenumber_per_m(lam_s, temperature_C)
            - self.wavenumber_per_m(lam_i, temperature_C)
            - self.grating_per_m(temperature_C)
        )

    def delta_k_detuning_per_m(self, detuning_rad_s: ArrayLike, temperature_C: ArrayLike) -> NDArray:
        """Collinear Delta k as a function of detuning Omega (signal at omega_p/2 + Omega).

        Even in Omega (swapping signal and idler changes nothing), which the spectrum uses.
        """
        w0 = self.omega_degenerate_rad_s
        om = np.asarray(detuning_rad_s, dtype=float)
        t = np.asarray(temperature_C, dtype=float)
        two_pi_c_nm = 2 * np.pi * SPEED_OF_LIGHT_M_PER_S * 1e9
        lam_s = two_pi_c_nm / (w0 + om)
        lam_i = two_pi_c_nm / (w0 - om)
        return self.wavenumber_per_m(self.pump_nm, t) - self.wavenumber_per_m(lam_s, t) - self.wavenumber_per_m(lam_i, t) - self.grating_per_m(t)

    def delta_k_degenerate_per_m(self, temperature_C: ArrayLike) -> NDArray:
        """Collinear Delta k at degeneracy (lam_s = lam_i = 2 lam_p), in rad/m."""
        t = np.asarray(temperature_C, dtype=float)
        return self.wavenumber_per_m(self.pump_nm, t) - 2 * self.wavenumber_per_m(self.degenerate_nm, t) - self.grating_per_m(t)

    def degeneracy_temperature_C(self) -> float:
        """Temperature where the degenerate collinear mismatch crosses zero (brentq)."""
        return _degeneracy_temperature_C(self)

    def collinear_wavelengths_nm(self, temperature_C: ArrayLike) -> tuple[NDArray, NDArray]:
        """Collinear phase-matched (signal, idler) wavelengths in nm; NaN where none exist.

        Roots of Delta k(Omega, T) = 0 with Omega > 0. With normal GVD at 1550 nm,
        Delta k(Omega) ~ Delta k0 - k'' Omega^2 decreases monotonically over
        0 < Omega < omega_p/4 (idler < 3.1 um), so a root exists there only where the
        degenerate mismatch Delta k0 is positive, i.e. above T_deg. A vectorised bisection
        on [0, omega_p/4] is used (Delta k < 0 at its upper end for T below ~390 degC).
        At exactly Delta k0 = 0 the root is degeneracy itself.
        """
        t = np.asarray(temperature_C, dtype=float)
        w0 = self.omega_degenerate_rad_s
        lo = np.zeros_like(t)
        hi = np.full_like(t, 0.5 * w0)
        has_root = (self.delta_k_degenerate_per_m(t) >= 0) & (self.delta_k_detuning_per_m(hi, t) < 0)
        for _ in range(60):  # 0.5 w0 / 2^60 ~ 1e-3 rad/s: far below any physical scale
            mid = 0.5 * (lo + hi)
            positive = self.delta_k_detuning_per_m(mid, t) > 0
            lo = np.where(positive, mid, lo)
            hi = np.where(positive, hi, mid)
        om = np.where(has_root, 0.5 * (lo + hi), np.nan)
        two_pi_c_nm = 2 * np.pi * SPEED_OF_LIGHT_M_PER_S * 1e9
        return two_pi_c_nm / (w0 + om), two_pi_c_nm / (w0 - om)

    def opening_angle_deg(self, temperature_C: ArrayLike) -> NDArray:
        """External half-angle (in air, degrees) of the degenerate non-collinear emission cone.

        Below T_deg no collinear pair is phase matched; the degenerate pair leaves
        symmetrically at internal angle theta_int to the pump with 2 k_s cos(theta_int) =
        k_p - K (longitudinal momentum; transverse momenta cancel). Reported is the
        half-angle outside the crystal, sin(theta_ext) = n_e sin(theta_int) (Snell at a
        facet normal to the pump), i.e. the angle of each photon to the pump axis; the full
        cone opening is twice this. The index is taken as n_e for all directions (valid for
        these mrad angles). 0 where a collinear solution exists (T >= T_deg).
        """
        t = np.asarray(temperature_C, dtype=float)
        k_s = self.wavenumber_per_m(self.degenerate_nm, t)
        cos_int = np.clip((self.wavenumber_per_m(self.pump_nm, t) - self.grating_per_m(t)) / (2 * k_s), -1.0, 1.0)
        sin_ext = self.n_e(self.degenerate_nm, t) * np.sqrt(1.0 - cos_int**2)
        theta = np.degrees(np.arcsin(np.clip(sin_ext, 0.0, 1.0)))
        return np.where(self.delta_k_degenerate_per_m(t) >= 0, 0.0, theta)

    # ----------------------------------------------------------------- biphoton and spectrum
    def biphoton_amplitude(self, signal_nm: ArrayLike, temperature_C: ArrayLike) -> NDArray:
        """Biphoton amplitude phi(omega_s) = sinc(Delta k L / 2), real, max 1 at Delta k = 0.

        With a collection geometry, ``|G(Delta k L / 2)|`` (the magnitude: the focused
        amplitude is complex, its phase a Gouy shift that no count rate sees).

        With a monochromatic pump the two-photon state is 1-D in omega_s. Integrating the
        nonlinear polarisation over z in [-L/2, L/2] (origin at the crystal centre) gives
        exactly L sinc(Delta k L/2); the phase exp(i Delta k L/2) of the [0, L] convention is
        only a choice of reference plane (a free-propagation spectral phase), which changes
        neither the spectral density, the brightness nor any statistic here, so it is dropped.
        """
        x = self.delta_k_per_m(signal_nm, temperature_C) * self.length_m / 2
        if self.focused:
            return np.abs(self.focused_amplitude(x))
        return _sinc(x)

    def spectral_density(self, detuning_rad_s: ArrayLike, temperature_C: ArrayLike) -> NDArray:
        """Pair spectral density per unit signal angular frequency, |phi|^2 = sinc^2(Delta k L/2)
        (``|G|^2`` into the fibres with a collection geometry)."""
        x = self.delta_k_detuning_per_m(detuning_rad_s, temperature_C) * self.length_m / 2
        return self._phase_matching_density(x)

    def detuning_grid_rad_s(self, omega_max_rad_s: float | None = None, refine: float = 1.0) -> NDArray:
        """Uniform detuning grid on [0, omega_max] that resolves the sinc lobes.

        The step puts _SAMPLES_PER_ZERO * refine samples in one sinc zero spacing where
        Delta k varies fastest, at the window edge (|d Delta k / d Omega| = 2 k'' Omega
        grows with Omega). The slope is evaluated at 25 degC; it moves by < 4 % over 0..120 degC.
        """
        om_max = self.window_detuning_rad_s if omega_max_rad_s is None else float(omega_max_rad_s)
        om_edge = self.window_detuning_rad_s
        h = 1e-4 * om_edge
        slope = abs(self.delta_k_detuning_per_m(om_edge + h, 25.0) - self.delta_k_detuning_per_m(om_edge - h, 25.0)) / (2 * h)
        zero_spacing = 2 * np.pi / (self.length_m * slope)
        n = max(int(np.ceil(om_max / zero_spacing * _SAMPLES_PER_ZERO * refine)), 64)
        n += n % 2  # even number of intervals for Simpson
        return np.linspace(0.0, om_max, n + 1)

    def spectrum_stats(self, temperature_C: ArrayLike, refine: float = 1.0) -> dict[str, NDArray] | dict[str, float]:
        """Mean, mode, standard deviation and FWHM (nm) of the pair spectrum in wavelength.

        The spectrum is |phi|^2 over signal frequency on the whole window (both photons of a
        pair appear; it is even in Omega). Converted to wavelength with |d omega/d lam| =
        2 pi c / lam^2: mean and std are computed as frequency integrals of lam(omega), which
        is the same change of variables without resampling; mode and FWHM use the density
        per nm. The mode is the highest point of the density per nm (the Jacobian favours the
        signal lobe), refined by a parabola; the FWHM is that of the peak holding the mode,
        between linearly interpolated half-maximum crossings (just above T_deg, while the
        dip between the lobes stays above half maximum, it spans both lobes).

        Mean and std depend on the window (the sinc^2 tails fall only as Omega^-4); mode and
        FWHM do not. See window_signal_min_nm.

        Args:
            temperature_C: scalar or array of temperatures.
            refine: grid refinement factor (for convergence checks).

        Returns:
            dict with keys mean_nm, mode_nm, std_nm, fwhm_nm (floats for a scalar input,
            arrays otherwise).
        """
        t = np.asarray(temperature_C, dtype=float)
        om_half = self.detuning_grid_rad_s(refine=refine)
        om = np.concatenate([-om_half[:0:-1], om_half])
        w = self.omega_degenerate_rad_s + om
        lam_nm = 2 * np.pi * SPEED_OF_LIGHT_M_PER_S * 1e9 / w
        keys = ("mean_nm", "mode_nm", "std_nm", "fwhm_nm")
        out = {k: np.empty(t.shape) for k in keys}
        for idx, tc in np.ndenumerate(t):
            half = self.spectral_density(om_half, tc)
            p_w = np.concatenate([half[:0:-1], half])
            for key, val in zip(keys, _stats_from_density(om, lam_nm, w, p_w)):
                out[key][idx] = val
        if t.ndim == 0:
            return {k: float(v) for k, v in out.items()}
        return out

    # ----------------------------------------------------------------- brightness
    def brightness_raw(self, temperature_C: ArrayLike) -> NDArray:
        """Unnormalised brightness, integral of sinc^2(Delta k L/2) d omega_s (times the filter), rad/s.

        Direct quadrature (Simpson on the uniform detuning grid). Without a filter the
        integral runs over the whole window; the slowly varying omega_s omega_i / (n_s n_i)
        prefactor of the SPDC rate is left out (it changes the result by < 3 % at 100 degC).
        """
        t = np.asarray(temperature_C, dtype=float)
        total = np.zeros(t.shape)
        for om_max, weight in self._brightness_pieces():
            grid = self.detuning_grid_rad_s(om_max)
            flat = t.reshape(-1)
            vals = np.empty(flat.shape)
            chunk = max(1, 2_000_000 // grid.size)  # bound the temporary (T x Omega) arrays
            for s in range(0, flat.size, chunk):
                dens = self.spectral_density(grid[None, :], flat[s : s + chunk, None])
                vals[s : s + chunk] = _simpson_uniform(dens, grid[1] - grid[0])
            total = total + weight * vals.reshape(t.shape)
        return total

    def _brightness_pieces(self) -> list[tuple[float, float]]:
        """Integration limits on |Omega| and weights that implement the filter by symmetry.

        The integrand is even in Omega, so integral_{a}^{b} = integral_0^{|a|} + integral_0^{b}
        for a < 0 < b. Singles: signal frequency inside the band [a, b]. Pairs: both
        omega_p/2 +/- Omega inside it, i.e. |Omega| <= min(|a|, b).
        """
        win = self.window_detuning_rad_s
        if self.filter_fwhm_nm is None:
            return [(win, 2.0)]
        two_pi_c = 2 * np.pi * SPEED_OF_LIGHT_M_PER_S
        lam_lo = (self.degenerate_nm - self.filter_fwhm_nm / 2) * 1e-9
        lam_hi = (self.degenerate_nm + self.filter_fwhm_nm / 2) * 1e-9
        w0 = self.omega_degenerate_rad_s
        b = min(two_pi_c / lam_lo - w0, win) if lam_lo > 0 else win
        a = min(w0 - two_pi_c / lam_hi, win)
        if self.filter_counts == "pairs":
            return [(min(a, b), 2.0)]
        return [(a, 1.0), (b, 1.0)]

    def brightness_rel(self, temperature_C: ArrayLike) -> NDArray | float:
        """Relative brightness B(T) / max_T B(T), in [0, 1].

        Inside TABLE_RANGE_C a cubic spline through B on a TABLE_STEP_K grid (built once
        per Crystal and cached) is used; it agrees with direct quadrature to < 1e-6
        (tested). Outside, direct quadrature. The maximum is refined by bounded
        optimisation on the direct quadrature.
        """
        t = np.asarray(temperature_C, dtype=float)
        spline, b_max = _brightness_table(self)
        inside = (t >= TABLE_RANGE_C[0]) & (t <= TABLE_RANGE_C[1])
        if np.all(inside):
            rel = spline(t) / b_max
        else:
            rel = np.where(inside, spline(np.clip(t, *TABLE_RANGE_C)) / b_max, self.brightness_raw(np.where(inside, TABLE_RANGE_C[0], t)) / b_max)
        rel = np.clip(rel, 0.0, 1.0)  # spline overshoot near the peak is < 1e-9
        return float(rel) if t.ndim == 0 else rel

    def brightness_rel_scalar(self, temperature_C: float) -> float:
        """:meth:`brightness_rel` of one temperature, without numpy (the engine's hot path).

        The same cubic spline, evaluated by Horner's rule on its coefficients (agrees with
        :meth:`brightness_rel` to rounding, ~1e-16); outside ``TABLE_RANGE_C`` it falls back to
        :meth:`brightness_rel`.
        """
        table = self.__dict__.get("_horner")
        if table is None:  # cached on the instance: an lru_cache lookup would hash the dataclass per call
            table = _brightness_horner(self)
            object.__setattr__(self, "_horner", table)
        x0, h, n, coef, inv_max = table
        t = float(temperature_C)
        u = (t - x0) / h
        if not 0.0 <= u <= n:
            return float(self.brightness_rel(t))
        i = min(int(u), n - 1)
        c3, c2, c1, c0 = coef[i]
        dx = t - (x0 + i * h)
        rel = (((c3 * dx + c2) * dx + c1) * dx + c0) * inv_max
        return 0.0 if rel < 0.0 else (1.0 if rel > 1.0 else rel)

    def peak_brightness_temperature_C(self) -> float:
        """Temperature of maximum brightness (bounded optimisation, cached)."""
        return _brightness_peak(self)[0]

    def temperature_acceptance_K(self) -> float:
        """Full width at half maximum of brightness_rel(T), in K (brentq on both sides)."""
        t_peak = self.peak_brightness_temperature_C()

        def f(tc: float) -> float:
            return float(self.brightness_rel(tc)) - 0.5  # a scalar temperature gives a float

        edges = []
        for step in (-0.5, 0.5):
            near = t_peak
            while f(near + step) > 0:
                near += step
            from scipy.optimize import brentq  # (scipy imported lazily: a CLI starts faster)

            edges.append(brentq(f, *sorted((near, near + step)), xtol=1e-6))
        return float(edges[1] - edges[0])


# --------------------------------------------------------------------- helpers and caches
@functools.lru_cache(maxsize=16)
def _gauss_legendre(n: int) -> tuple[NDArray, NDArray]:
    return np.polynomial.legendre.leggauss(n)


#: Beyond this many nodes :func:`_quadrature_nodes` uses panels (``leggauss(n)`` costs ``n^2`` memory
#: and ~``n^3`` time: 0.05 s at 500 nodes, 1.3 s at 1000, 27 s at 4000).
_SINGLE_RULE_NODES = 512
#: Nodes per panel of the composite rule; a panel spans at most 12 rad of ``x u``.
_PANEL_NODES = 32
#: ``|x|`` from which the endpoint series may replace the quadrature; its number of terms.
_ASYMPTOTIC_X = 400.0
_ASYMPTOTIC_TERMS = 20


@functools.lru_cache(maxsize=16)
def _quadrature_nodes(n: int) -> tuple[NDArray, NDArray]:
    """Nodes and weights on [-1, 1] that integrate ``exp(i x u)`` x a smooth weight for ``|x| <= n - 64``.

    One Gauss-Legendre rule of ``n`` nodes up to :data:`_SINGLE_RULE_NODES`; beyond, ``m`` panels of
    :data:`_PANEL_NODES` nodes with ``2 (n - 64) / m <= 12`` rad of phase each (a 32-node rule is exact
    to degree 63: its error on ``exp(i 6 t)`` is ~6^64/64! ~ 1e-39).
    """
    if n <= _SINGLE_RULE_NODES:
        return _gauss_legendre(n)
    m = math.ceil(2 * (n - 64) / 12.0)
    t, wt = _gauss_legendre(_PANEL_NODES)
    edges = np.linspace(-1.0, 1.0, m + 1)
    half = 0.5 * (edges[1:] - edges[:-1])
    mid = 0.5 * (edges[1:] + edges[:-1])
    return (mid[:, None] + half[:, None] * t[None, :]).reshape(-1), (half[:, None] * wt[None, :]).reshape(-1)


#: Half-width of the |G|^2 table in x = Delta k L / 2 (the default crystal's window spans
#: -69..+31 over the brightness table's -20..120 degC); step of the table.
_FOCUS_TABLE_X = 160.0
_FOCUS_TABLE_STEP = 0.01
#: The widest table (``2 x 2000 / 0.01`` nodes, ~2 s to build); beyond it, and beyond the series'
#: start, :meth:`Crystal.focused_amplitude` is called directly.
_FOCUS_TABLE_MAX_X = 2000.0


@functools.lru_cache(maxsize=32)
def _focus_table(crystal: Crystal):
    """``(CubicSpline of |G(x)|^2 on [-X, X], X)``: |G|^2 is smooth on the scale of 1 in x, so a
    0.01 step interpolates it to ~1e-9 (tested against the direct quadrature)."""
    from scipy.interpolate import CubicSpline

    half = _FOCUS_TABLE_X
    if _focus_range_x(crystal) > half:  # a long crystal (or fast expansion) sweeps more lobes: up to the series' start
        half = math.ceil(min(_focus_range_x(crystal), crystal._asymptotic_from_x(), _FOCUS_TABLE_MAX_X))
    n = int(round(2 * half / _FOCUS_TABLE_STEP))
    x = np.linspace(-half, half, n + 1)
    # The quadrature (~0.3 s) is kept in the disk cache, keyed by the crystal, the grid and this module's code.
    g2 = cached_arrays("focus", repr((crystal, half, _FOCUS_TABLE_STEP)), (__name__,), lambda: {"g2": np.abs(crystal.focused_amplitude(x)) ** 2})["g2"]
    return CubicSpline(x, g2), half


def _focus_range_x(crystal: Crystal) -> float:
    """``max |x|`` over the spectral window at the brightness table's two end temperatures."""
    om = crystal.detuning_grid_rad_s()
    return float(max(np.max(np.abs(crystal.delta_k_detuning_per_m(om, t))) for t in TABLE_RANGE_C) * crystal.length_m / 2)


def _simpson_uniform(y: NDArray, h: float) -> NDArray:
    """Composite Simpson rule along the last axis (even number of intervals)."""
    return h / 3 * (y[..., 0] + y[..., -1] + 4 * y[..., 1:-1:2].sum(axis=-1) + 2 * y[..., 2:-1:2].sum(axis=-1))


def _stats_from_density(om: NDArray, lam_nm: NDArray, w: NDArray, p_w: NDArray) -> tuple[float, float, float, float]:
    """Mean, mode, std, FWHM (nm) from a density per unit omega on a uniform Omega grid."""
    h = om[1] - om[0]
    norm = _simpson_uniform(p_w, h)
    mean = _simpson_uniform(p_w * lam_nm, h) / norm
    var = _simpson_uniform(p_w * (lam_nm - mean) ** 2, h) / norm
    p_lam = p_w * w**2  # density per unit wavelength, up to a constant (|d omega/d lam| ~ omega^2)
    i = int(np.argmax(p_lam))
    if 0 < i < len(p_lam) - 1:
        y0, y1, y2 = p_lam[i - 1], p_lam[i], p_lam[i + 1]
        denom = y0 - 2 * y1 + y2
        shift = 0.5 * (y0 - y2) / denom if denom < 0 else 0.0
        peak = y1 - 0.25 * (y0 - y2) * shift
    else:
        shift, peak = 0.0, p_lam[i]
    mode = 2 * np.pi * SPEED_OF_LIGHT_M_PER_S * 1e9 / (w[i] + shift * h)
    half = 0.5 * peak
    edges = []
    for step in (-1, 1):
        j = i
        while 0 <= j + step < len(p_lam) and p_lam[j + step] >= half:
            j += step
        k = j + step
        if not 0 <= k < len(p_lam):
            edges.append(np.nan)
            continue
        frac = (p_lam[j] - half) / (p_lam[j] - p_lam[k])
        edges.append(lam_nm[j] + frac * (lam_nm[k] - lam_nm[j]))
    return float(mean), float(mode), float(np.sqrt(var)), float(abs(edges[1] - edges[0]))


@functools.lru_cache(maxsize=32)
def _degeneracy_temperature_C(crystal: Crystal) -> float:
    from scipy.optimize import brentq

    return float(brentq(lambda tc: float(crystal.delta_k_degenerate_per_m(tc)), -100.0, 250.0, xtol=1e-9))


@functools.lru_cache(maxsize=32)
def _brightness_grid(crystal: Crystal) -> tuple[NDArray, NDArray]:
    """B(T) by direct quadrature on the table grid (the expensive step, done once)."""
    n = int(round((TABLE_RANGE_C[1] - TABLE_RANGE_C[0]) / TABLE_STEP_K))
    t_grid = np.linspace(*TABLE_RANGE_C, n + 1)
    # ~0.2 s of quadrature, kept in the disk cache (the crystal and this module's code are its key).
    b = cached_arrays("brightness", repr((crystal, TABLE_RANGE_C, TABLE_STEP_K)), (__name__,), lambda: {"b": crystal.brightness_raw(t_grid)})["b"]
    return t_grid, b


@functools.lru_cache(maxsize=32)
def _brightness_peak(crystal: Crystal) -> tuple[float, float]:
    """(T_peak, B_max): the best table node, then bounded optimisation around it."""
    t_grid, b = _brightness_grid(crystal)
    k = int(np.argmax(b))
    lo, hi = t_grid[max(k - 1, 0)], t_grid[min(k + 1, len(t_grid) - 1)]
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(lambda tc: -float(crystal.brightness_raw(tc)), bounds=(lo, hi), method="bounded", options={"xatol": 1e-6})
    return float(res.x), float(-res.fun)


@functools.lru_cache(maxsize=32)
def _brightness_table(crystal: Crystal):
    """``(CubicSpline through the table, B_max)``."""
    from scipy.interpolate import CubicSpline

    t_grid, b = _brightness_grid(crystal)
    return CubicSpline(t_grid, b), _brightness_peak(crystal)[1]


@functools.lru_cache(maxsize=32)
def _brightness_horner(crystal: Crystal) -> tuple[float, float, int, list, float]:
    """The table spline as plain floats: ``(x0, h, intervals, [(c3, c2, c1, c0)], 1 / B_max)``."""
    spline, b_max = _brightness_table(crystal)
    x = spline.x
    coef = [tuple(float(v) for v in col) for col in spline.c.T]
    return float(x[0]), float(x[1] - x[0]), len(x) - 1, coef, 1.0 / b_max
