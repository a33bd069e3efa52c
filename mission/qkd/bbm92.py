"""BBM92 with a CW SPDC source: coincidences, accidentals, QBER, asymptotic and finite-size secure key.

**Counts** (Neumann et al., PRA 104, 022406 (2021), App. B, for a CW source). With ``R`` pairs
per second leaving the source and arms of efficiency ``eta_A``, ``eta_B`` and noise (dark plus
background) ``N_A``, ``N_B`` [1/s], the singles are ``S = R eta + N``; each arm's detectors lose
``d = 1 / (1 + S tau_dead / n_det)`` to their non-paralysable dead time (the counts shared by
``n_det`` detectors). In a coincidence window of full width ``tau_c``:

- true coincidences ``T = R eta_A eta_B d_A d_B erf(sqrt(ln 2) tau_c / t_Delta)``: the share of a
  Gaussian coincidence peak of FWHM ``t_Delta = sqrt(j_A^2 + j_B^2)`` inside the window;
- accidentals ``A = (S_A d_A)(S_B d_B) tau_c``: uncorrelated clicks, which for a CW source are
  the multi-pair emissions (other pairs' photons), the dark counts and the background alike.

**QBER** ``E = (e_int T + A / 2) / (T + A)``: a true coincidence is wrong with the intrinsic
probability ``e_int = (1 - V) / 2`` set by the entanglement visibility ``V``; an accidental is a
coin toss. With no pairs, ``E = 1/2``.

**Asymptotic key** (Ma, Fung & Lo, PRA 76, 012307 (2007), eq. (10) with bit and phase errors
equal, as in a depolarising channel), per coincidence of the block, with the passive 50:50
basis choice sifting half:

    K_inf = C / 2 x [1 - f h(E) - h(E)],

zero at ``E = 11.0 %`` for ``f = 1``.

**Finite key**, one block per pass (Tomamichel, Lim, Gisin & Renner, Nat. Commun. 3, 634
(2012), eq. (2)): of the ``N = C / 2`` sifted bits, ``k`` are disclosed to estimate the phase
error and ``n = N - k`` are key,

    l = n [1 - h(E + mu)] - f n h(E) - log2(2 / (eps_sec^2 eps_cor)),
    mu = sqrt((n + k) / (n k) x (k + 1) / k x ln(2 / eps_sec)),

with ``k`` chosen per block for the longest key (a scan of ``k / N``). The error rate is the
expected one (no shot noise is drawn: the same scenario gives the same key), and the bit and
phase error rates are taken equal, as in the asymptotic bound. As the block grows, the
optimal ``k / N`` falls and ``l / N`` approaches ``1 - (1 + f) h(E)``, the asymptotic fraction.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import erf, log, log2, sqrt

import numpy as np

__all__ = ["binary_entropy", "window_fraction", "dead_time_factor", "Counts", "counts", "qber", "asymptotic_key_bits", "finite_key_bits", "QBER_LIMIT_F1"]

#: The QBER at which 1 - 2 h(E) = 0: the asymptotic BBM92/BB84 limit with ideal error correction.
QBER_LIMIT_F1 = 0.110028

_erf = np.vectorize(erf, otypes=[float])


def binary_entropy(x):
    """``h(x) = -x log2 x - (1 - x) log2(1 - x)`` (0 at 0 and 1)."""
    p = np.clip(np.asarray(x, float), 0.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = -p * np.log2(p) - (1.0 - p) * np.log2(1.0 - p)
    return np.where((p <= 0.0) | (p >= 1.0), 0.0, out)


def window_fraction(window_s, jitter_fwhm_s: float):
    """The share of a Gaussian coincidence peak of FWHM ``jitter_fwhm_s`` inside a window of full width ``window_s``."""
    w = np.asarray(window_s, float)
    if jitter_fwhm_s <= 0.0:
        return np.ones_like(w)
    with np.errstate(over="ignore"):
        x = np.minimum(sqrt(log(2.0)) * w / jitter_fwhm_s, 10.0)  # erf(10) is 1 to double precision
    return _erf(x)


def dead_time_factor(rate_hz, dead_time_s: float, detectors: int = 1):
    """The share of clicks a non-paralysable dead time keeps, the rate shared by ``detectors`` alike."""
    return 1.0 / (1.0 + np.asarray(rate_hz, float) * dead_time_s / detectors)


@dataclass(frozen=True)
class Counts:
    """Coincidence rates at each sample [1/s]: ``true`` and ``accidental`` in the window, their ``errors``."""

    true: np.ndarray
    accidental: np.ndarray
    errors: np.ndarray

    @property
    def total(self) -> np.ndarray:
        """All coincidences in the window [1/s]."""
        return self.true + self.accidental


def counts(
    pair_rate_hz,
    eta_a,
    eta_b,
    noise_a_hz,
    noise_b_hz,
    window_s,
    jitter_fwhm_s: float,
    intrinsic_qber: float,
    dead_a_s: float = 0.0,
    dead_b_s: float = 0.0,
    detectors_a: int = 1,
    detectors_b: int = 1,
) -> Counts:
    """Coincidences, accidentals and erroneous coincidences per second (see the module notes); arrays broadcast."""
    R = np.asarray(pair_rate_hz, float)
    s_a = R * eta_a + noise_a_hz
    s_b = R * eta_b + noise_b_hz
    d_a = dead_time_factor(s_a, dead_a_s, detectors_a)
    d_b = dead_time_factor(s_b, dead_b_s, detectors_b)
    w = np.asarray(window_s, float)
    true = R * eta_a * eta_b * d_a * d_b * window_fraction(w, jitter_fwhm_s)
    acc = s_a * d_a * s_b * d_b * w
    return Counts(true, acc, intrinsic_qber * true + 0.5 * acc)


def qber(coincidences, errors):
    """The error rate ``errors / coincidences`` (1/2, a coin toss, where nothing coincides)."""
    c = np.asarray(coincidences, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(c > 0, np.asarray(errors, float) / np.where(c > 0, c, 1.0), 0.5)


def asymptotic_key_bits(coincidences, error_rate, ec_efficiency: float = 1.0):
    """Ma, Fung & Lo's asymptotic BBM92 key from ``coincidences`` at QBER ``error_rate`` (>= 0; module notes)."""
    h = binary_entropy(error_rate)
    return np.maximum(0.5 * np.asarray(coincidences, float) * (1.0 - ec_efficiency * h - h), 0.0)


_TEST_SHARES = np.geomspace(1e-5, 0.5, 120)


def finite_key_bits(sifted_bits, error_rate, ec_efficiency: float = 1.0, eps_sec: float = 1e-10, eps_cor: float = 1e-15):
    """Tomamichel et al.'s finite key of blocks of ``sifted_bits``, each test sample chosen for the most key (>= 0).

    Arrays broadcast (one block per element); a scalar in gives a float out.
    """
    N = np.asarray(sifted_bits, float)
    E = np.broadcast_to(np.asarray(error_rate, float), N.shape)
    k = np.maximum(np.floor(_TEST_SHARES * N[..., None]), 1.0)
    n = N[..., None] - k
    with np.errstate(divide="ignore", invalid="ignore"):
        # In logs: 2 / (eps_sec^2 eps_cor) underflows for eps below ~1e-103 (the schema accepts any eps in (0, 1)).
        mu = np.sqrt((n + k) / (n * k) * (k + 1.0) / k * (log(2.0) - log(eps_sec)))
        ell = (
            n * (1.0 - binary_entropy(np.minimum(E[..., None] + np.nan_to_num(mu, nan=1.0), 0.5)))
            - ec_efficiency * n * binary_entropy(E)[..., None]
            - (1.0 - 2.0 * log2(eps_sec) - log2(eps_cor))
        )
    ell = np.where((n >= 1.0) & (E[..., None] < 0.5), ell, 0.0)
    out = np.maximum(ell.max(axis=-1), 0.0)
    return float(out) if out.ndim == 0 else out
