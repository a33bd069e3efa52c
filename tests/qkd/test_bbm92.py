"""BBM92 for a CW source: counts and asymptotic key against bbm92-cw, the QBER limits, the finite key."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mission.qkd.bbm92 import QBER_LIMIT_F1, asymptotic_key_bits, binary_entropy, counts, dead_time_factor, finite_key_bits, qber, window_fraction

# bbm92-cw 0.0.2 (PyPI; Neumann et al., PRA 104, 022406 (2021)), SKR(name, d=2, t_delta=jitter,
# eff_A=eta_A/2, eff_B=eta_B/2, DC_A=N_A/2, DC_B=N_B/2, e_b=2 e, e_p=2 e, f=1.1, t_dead=0, custom=True),
# evaluated at x = [window, R] (its d = 2 detectors per side carry half the efficiency and noise each,
# and its e_b counts errors on half the detector pairs: e_b = 2 e_int). Output pasted:
#   (R, eta_A, eta_B, N_A, N_B, window, jitter, e) -> custom_performance, error_rate, raw_rate
BBM92_CW = [
    ((2e5, 0.2, 5e-3, 500, 1600, 1e-9, 224e-12, 0.01), 82.71899801689284, 0.010257849280254349, 100.05263530133452),
    ((5.9e6, 1e-3, 3e-4, 300, 2000, 2e-9, 500e-12, 0.02), 0.5153156988416369, 0.03235124202740863, 0.9083718038317746),
    ((1e6, 1e-4, 1e-4, 1e4, 1e4, 1e-9, 300e-12, 0.005), -0.060941520553745, 0.4558110121832101, 0.056004565810693636),
]


@pytest.mark.parametrize("case", BBM92_CW)
def test_counts_and_asymptotic_key_match_bbm92_cw(case):
    (R, ea, eb, na, nb, w, j, e), key, err, raw = case
    c = counts(R, ea, eb, na, nb, w, j, e)
    q = float(qber(c.total, c.errors))
    assert q == pytest.approx(err, rel=1e-9)
    assert 0.5 * float(c.total) == pytest.approx(raw, rel=1e-9)  # their raw rate: sifted coincidences per second
    assert float(asymptotic_key_bits(c.total, q, 1.1)) == pytest.approx(max(key, 0.0), rel=1e-9, abs=1e-12)


def test_qber_is_one_half_with_only_background():
    c = counts(0.0, 0.1, 0.1, 1e4, 1e4, 1e-9, 1e-10, 0.01)
    assert float(c.true) == 0.0 and float(c.accidental) > 0
    assert float(qber(c.total, c.errors)) == 0.5
    # and tends to it as the background swamps the pairs
    qs = [float(qber(cc.total, cc.errors)) for cc in (counts(1e5, 1e-3, 1e-3, n, n, 1e-9, 1e-10, 0.01) for n in (1e2, 1e4, 1e6, 1e8))]
    assert all(a < b for a, b in zip(qs, qs[1:], strict=False)) and qs[-1] == pytest.approx(0.5, abs=1e-3)


def test_key_vanishes_above_the_11_percent_limit():
    # 1 - 2 h(E) = 0 at E = 11.0 % (Shor & Preskill's BB84 limit, as for BBM92 with f = 1)
    assert float(binary_entropy(QBER_LIMIT_F1)) == pytest.approx(0.5, abs=1e-6)
    assert float(asymptotic_key_bits(1e6, 0.109, 1.0)) > 0
    assert float(asymptotic_key_bits(1e6, 0.111, 1.0)) == 0.0
    assert finite_key_bits(1e12, 0.111, 1.0) == 0.0
    assert float(asymptotic_key_bits(1e6, 0.0, 1.0)) == pytest.approx(0.5e6)  # half sifted, no cost at E = 0


def test_finite_key_approaches_the_asymptotic_as_the_block_grows():
    e, f = 0.02, 1.1
    ratios = [finite_key_bits(n, e, f) / (n * (1 - (1 + f) * float(binary_entropy(e)))) for n in (1e4, 1e6, 1e8, 1e10, 1e12)]
    assert all(a < b for a, b in zip(ratios, ratios[1:], strict=False))
    assert ratios[0] < 0.5 and ratios[-1] > 0.99
    assert all(r <= 1.0 for r in ratios)
    assert finite_key_bits(1e3, e, f) == 0.0  # too short a block for the security parameters
    both = finite_key_bits(np.array([1e6, 1e8]), np.array([e, e]), f)
    assert both == pytest.approx([finite_key_bits(1e6, e, f), finite_key_bits(1e8, e, f)])


def test_window_and_dead_time_limits():
    # a window of one FWHM holds erf(sqrt(ln 2)) = 76.1 % of a Gaussian peak; of 3 FWHM, 99.96 %
    assert float(window_fraction(1e-10, 1e-10)) == pytest.approx(0.76096, abs=1e-5)
    assert float(window_fraction(3e-10, 1e-10)) == pytest.approx(0.99959, abs=1e-5)
    assert float(window_fraction(1e-12, 0.0)) == 1.0
    # non-paralysable: at a rate of 1/tau per detector, half the clicks survive
    assert float(dead_time_factor(4e6, 1e-6, 4)) == pytest.approx(0.5)


_rate = st.floats(0.0, 1e8)
_eta = st.floats(1e-9, 1.0)
_noise = st.floats(0.0, 1e8)


@settings(max_examples=200, deadline=None)
@given(_rate, _eta, _eta, _noise, _noise, st.floats(1e-11, 1e-7), st.floats(0.0, 1e-9), st.floats(0.0, 0.49), st.floats(0.0, 1e-5))
def test_counts_and_key_stay_physical(R, ea, eb, na, nb, w, j, e, dead):
    c = counts(R, ea, eb, na, nb, w, j, e, dead, dead, 4, 4)
    assert float(c.true) >= 0 and float(c.accidental) >= 0
    q = float(qber(c.total, c.errors))
    assert 0.0 <= q <= 0.5 + 1e-12
    assert float(c.true) <= R * ea * eb * (1 + 1e-12)  # no more true coincidences than pairs reaching both
    asym = float(asymptotic_key_bits(c.total, q, 1.0))
    assert 0.0 <= asym <= 0.5 * float(c.total) * (1 + 1e-12)


@settings(max_examples=100, deadline=None)
@given(st.floats(1.0, 1e14), st.floats(0.0, 0.2), st.floats(1.0, 1.5))
def test_finite_key_is_never_above_the_asymptotic(n, e, f):
    # the finite key of N sifted bits is at most N [1 - (1 + f) h(E)], the asymptotic key of 2N coincidences
    finite = finite_key_bits(n, e, f)
    assert 0.0 <= finite <= float(asymptotic_key_bits(2 * n, e, f)) + 1e-6


def test_the_finite_key_takes_any_security_parameter_the_schema_accepts():
    """Issue 24's hostile pass: eps_sec = eps_cor = 1e-320 (inside their (0, 1) range) made eps_sec^2 eps_cor
    underflow to 0 and the mission died in ZeroDivisionError. The penalty log2(2 / (eps_sec^2 eps_cor)) is
    1 - 2 log2(eps_sec) - log2(eps_cor) (Tomamichel et al., Nat. Commun. 3, 634 (2012), Eq. 2): 3186.6 bits here."""
    n, e = 1e7, 0.02
    tiny = finite_key_bits(n, e, 1.1, eps_sec=1e-320, eps_cor=1e-320)
    default = finite_key_bits(n, e, 1.1)
    assert np.isfinite(tiny) and 0 < tiny < default
    # Each factor 10 less in eps_cor costs log2(10) = 3.32 bits of key, whatever the block.
    assert finite_key_bits(n, e, 1.1, eps_cor=1e-16) == pytest.approx(default - np.log2(10.0), abs=1e-6)
