"""Gaussian-mode coupling: the closed form against a numerical overlap and textbook limits."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mission.scenario import load_scenario
from mission.source.coupling import Coupling, FocusedMode, image_waist, mode_overlap
from mission.source.model import SourceModel

LAM_UM = 1.55
ONE_MICRON = 1.0


def _beam(x, y, waist, z, lam):
    """Field of a Gaussian beam a distance z past its waist (Siegman, Lasers, eq. 17.5)."""
    zr = np.pi * waist**2 / lam
    w = waist * np.sqrt(1 + (z / zr) ** 2)
    inv_r = z / (z**2 + zr**2)
    k = 2 * np.pi / lam
    return (waist / w) * np.exp(-(x**2 + y**2) / w**2 - 1j * k * (x**2 + y**2) * inv_r / 2)


@pytest.mark.parametrize(
    "w1, w2, d, r",
    [(21.4, 21.4, 0.0, 10.0), (21.4, 21.4, 1500.0, 0.0), (15.0, 25.0, 800.0, 12.0), (21.4, 18.0, -600.0, 30.0)],
)
def test_closed_form_matches_numerical_overlap_integral(w1, w2, d, r):
    # Independent reference: the overlap integral |<E1|E2>|^2 / (<E1|E1><E2|E2>) on a grid.
    n, half = 801, 160.0
    x = np.linspace(-half, half, n)
    xx, yy = np.meshgrid(x, x, indexing="ij")
    e1 = _beam(xx - r, yy, w1, d, LAM_UM)  # beam 1 propagated by d to the waist plane of beam 2
    e2 = _beam(xx, yy, w2, 0.0, LAM_UM)
    num = abs(np.sum(e1 * np.conj(e2))) ** 2 / (np.sum(abs(e1) ** 2) * np.sum(abs(e2) ** 2))
    assert float(mode_overlap(w1, w2, d, r, LAM_UM)) == pytest.approx(num, abs=1e-6)


def test_textbook_limits():
    w = 21.4
    # Lateral offset of matched modes: eta = exp(-r^2/w^2) (Marcuse 1977, eq. 17).
    for r in (5.0, 20.0, 40.0):
        assert float(mode_overlap(w, w, 0.0, r, LAM_UM)) == pytest.approx(np.exp(-(r**2) / w**2), rel=1e-12)
    # Axial gap of matched modes: eta = 1 / (1 + (lambda d / (2 pi w^2))^2) (Joyce & DeLoach 1984).
    for d in (100.0, 1000.0, 5000.0):
        expected = 1 / (1 + (LAM_UM * d / (2 * np.pi * w**2)) ** 2)
        assert float(mode_overlap(w, w, d, 0.0, LAM_UM)) == pytest.approx(expected, rel=1e-12)
    # Waist mismatch: eta = (2 w1 w2 / (w1^2 + w2^2))^2.
    assert float(mode_overlap(10.0, 20.0, 0.0, 0.0, LAM_UM)) == pytest.approx((400 / 500) ** 2, rel=1e-12)


def test_thin_lens_imaging_limits():
    f = 260.0
    # Object waist in the front focal plane: image waist at the back focal plane, w' = lambda f / (pi w0)
    # (Self 1983, and Siegman ch. 20).
    w_img, s_img = image_waist(5.2, f, f, LAM_UM)
    assert s_img == pytest.approx(f, abs=1e-9)
    assert w_img == pytest.approx(LAM_UM * f / (np.pi * 5.2), rel=1e-12)
    # Far from the lens (Rayleigh range negligible) the imaging law 1/s + 1/s' = 1/f holds.
    w_img, s_img = image_waist(0.5, 5000.0, f, LAM_UM)
    assert s_img == pytest.approx(1 / (1 / f - 1 / 5000.0), rel=1e-3)


def test_leo_optimum_is_derived_from_the_geometry_and_sits_at_the_papers_z0():
    model = SourceModel.from_config(*_leo())
    c = model.coupling
    w1, s1 = c.input.waist(LAM_UM)
    w2, s2 = c.output.waist(LAM_UM)
    # The optimum is where the two waist planes meet (maximised numerically in the model).
    assert c.optimum_z_um == pytest.approx(s1 + s2, abs=0.01 * ONE_MICRON)
    # Paper, Methods: Z0 = 1580 um; the leo.yaml optics were chosen to put it there.
    assert c.optimum_z_um == pytest.approx(1580.0, abs=5 * ONE_MICRON)
    # DESIGN.md: a waist of ~12-25 um gives lateral 1/e^2 tolerances of ~15-35 um and axial ~1-6 mm.
    assert 12.0 < w1 < 25.0
    assert 15.0 < c.lateral_tolerance_um() < 35.0
    assert 1000.0 < c.axial_tolerance_um() < 6000.0
    # Matched modes: the lateral 1/e^2 point is sqrt(2) w (from eta = exp(-r^2/w^2)).
    assert c.lateral_tolerance_um() == pytest.approx(np.sqrt(2) * w1, abs=0.01 * ONE_MICRON)


def _leo():
    s = load_scenario("scenarios/leo.yaml")
    return s.source, s.bench


@settings(max_examples=200, deadline=None)
@given(
    x=st.floats(-500, 500),
    y=st.floats(-500, 500),
    z=st.floats(0, 6000),
    mfd=st.floats(3, 20),
    f=st.floats(100, 2000),
    extra=st.floats(1, 500),
)
def test_efficiency_is_a_probability(x, y, z, mfd, f, extra):
    m = FocusedMode(mfd, f, f + extra)
    eta = float(Coupling(m, FocusedMode(10.4, 260.0, 291.2)).efficiency(x, y, z))
    assert 0.0 <= eta <= 1.0 + 1e-12
