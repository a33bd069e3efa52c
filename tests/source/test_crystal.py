"""Tests of the plane-wave PPLN crystal model (mission.source.crystal) and its characterisation."""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mission.constants import SPEED_OF_LIGHT_M_PER_S
from mission.reporting.source_report import TABLE_COLUMNS, crystal_table, plot_crystal
from mission.source.crystal import TABLE_RANGE_C, Crystal, n_e_gayer

CRYSTAL = Crystal()
T_DEG = CRYSTAL.degeneracy_temperature_C()


def _jundt_n_e(wavelength_um: float, temperature_C: float) -> float:
    """Congruent (undoped) LiNbO3 n_e, D. H. Jundt, Opt. Lett. 22, 1553 (1997), Table 1.

    A different crystal (no MgO) and a different data set from Gayer 2008, used only as an
    order-of-magnitude cross-check of the temperature dependence.
    """
    f = (temperature_C - 24.5) * (temperature_C + 570.82)
    a = (5.35583, 0.100473, 0.20692, 100.0, 11.34927, 1.5334e-2)
    b = (4.629e-7, 3.862e-8, -0.89e-8, 2.657e-5)
    lam2 = wavelength_um**2
    return float(np.sqrt(a[0] + b[0] * f + (a[1] + b[1] * f) / (lam2 - (a[2] + b[2] * f) ** 2) + (a[3] + b[3] * f) / (lam2 - a[4] ** 2) - a[5] * lam2))


# ------------------------------------------------------------------------ Sellmeier
def test_sellmeier_golden_values():
    # Gayer et al. 2008 at its reference temperature (f = 0, only the a-coefficients act):
    # n_e(1.55 um, 24.5 C) = 2.13057 (value quoted in the project brief), to 1e-5.
    assert n_e_gayer(1.55, 24.5) == pytest.approx(2.13057, abs=1e-5)
    # Independent implementation of the same Gayer equation: spdcalc (github kshalm/spdcalc,
    # src/crystal/linb_mgo.rs, doctest) gives n_e(720 nm, 30 C) = 2.1794028591633747.
    # This checks the b-coefficients and f(T), not the physics: same equation, other code.
    assert CRYSTAL.n_e(720.0, 30.0) == pytest.approx(2.1794028591633747, abs=1e-12)


def test_sellmeier_physical_checks():
    # Normal dispersion across the pump-to-idler range.
    lam = np.linspace(700, 2200, 50)
    assert np.all(np.diff(CRYSTAL.n_e(lam, 25.0)) < 0)
    # dn_e/dT > 0. Gayer's QPM-derived fit gives ~2.7e-4 /K at 1550 nm, several times
    # Jundt 1997's 3.8e-5 /K for undoped CLN: QPM data constrain index *differences*, not
    # absolute dn/dT. Bound: 1e-5 .. 5e-4 /K.
    for lam_nm in (775.0, 1064.0, 1550.0):
        dndt = (CRYSTAL.n_e(lam_nm, 25.5) - CRYSTAL.n_e(lam_nm, 24.5)) / 1.0
        assert 1e-5 < dndt < 5e-4

    # What phase matching feels: d(k_p - 2 k_s)/dT from the indices alone. Gayer 52.4 rad/m/K,
    # Jundt (undoped CLN) 55.0 rad/m/K; MgO doping may shift it, so agree to 15 %.
    def dk_index(n):
        return 2 * np.pi * ((n(0.775, 25.5) - n(0.775, 24.5)) / 0.775e-6 - 2 * (n(1.55, 25.5) - n(1.55, 24.5)) / 1.55e-6)

    gayer = dk_index(lambda lam, t: float(n_e_gayer(lam, t)))
    assert gayer == pytest.approx(dk_index(_jundt_n_e), rel=0.15)


def test_poling_period_expansion():
    assert CRYSTAL.poling_period_um(25.0) == pytest.approx(19.388, abs=1e-12)
    # 75 K: 19.388 (1 + 1.54e-5*75 + 5.3e-9*75^2) um
    assert CRYSTAL.poling_period_um(100.0) == pytest.approx(19.388 * (1 + 1.155e-3 + 2.98125e-5), rel=1e-12)


# ------------------------------------------------------------------------ phase matching
def test_degenerate_mismatch_values_and_t_deg():
    # Paper, Supplementary Note 1: collinear SPDC vanishes below ~25 C -> T_deg within 0.5 K.
    assert abs(T_DEG - 25.0) < 0.5
    assert abs(CRYSTAL.delta_k_degenerate_per_m(T_DEG)) < 1e-6
    # Regression values from the brief (Delta k ~ -300 rad/m at 20 C, +276 at 30 C), 5 rad/m.
    assert CRYSTAL.delta_k_degenerate_per_m(20.0) == pytest.approx(-300.0, abs=5.0)
    assert CRYSTAL.delta_k_degenerate_per_m(30.0) == pytest.approx(276.0, abs=5.0)
    # The degenerate case of the general mismatch agrees.
    assert CRYSTAL.delta_k_per_m(1550.0, 30.0) == pytest.approx(CRYSTAL.delta_k_degenerate_per_m(30.0), abs=1e-6)


def test_collinear_wavelengths():
    below = np.array([-20.0, 0.0, 20.0, T_DEG - 0.01])
    s, i = CRYSTAL.collinear_wavelengths_nm(below)
    assert np.all(np.isnan(s)) and np.all(np.isnan(i))
    above = np.array([T_DEG + 0.01, 26.0, 30.0, 60.0, 100.0, 120.0])
    s, i = CRYSTAL.collinear_wavelengths_nm(above)
    assert np.all(s < 1550.0) and np.all(i > 1550.0)
    np.testing.assert_allclose(1 / s + 1 / i, 1 / 775.0, rtol=1e-9)
    # They are roots: |Delta k| < 0.01 rad/m (a 1e-4 part of one sinc zero spacing, 628 rad/m).
    assert np.all(np.abs(CRYSTAL.delta_k_per_m(s, above)) < 1e-2)
    # Signal moves away from degeneracy monotonically with T.
    assert np.all(np.diff(s) < 0)


def test_split_grows_like_sqrt():
    def split(dt):
        s, i = CRYSTAL.collinear_wavelengths_nm(T_DEG + dt)
        return float(i - s)

    # Delta k0 ~ (T - T_deg) and Delta k(Omega) ~ Delta k0 - k'' Omega^2 => Omega ~ sqrt(T - T_deg).
    assert split(0.04) / split(0.01) == pytest.approx(2.0, rel=0.01)
    assert split(4.0) / split(1.0) == pytest.approx(2.0, rel=0.03)
    # Tens of nm within one kelvin ("several nm" in the paper's prose holds only within ~0.05 K).
    assert 30.0 < split(1.0) < 100.0
    assert split(0.01) < 10.0


def test_mismatch_matches_quadratic_expansion():
    # Delta k(Omega) = Delta k0 - k'' Omega^2 + O(Omega^4), with k'' = d^2k/d omega^2 at
    # omega_p/2 from a separate 5-point derivative of k(omega) = n_e omega / c.
    w0 = CRYSTAL.omega_degenerate_rad_s
    tc = 40.0

    def k(w):
        lam_nm = 2 * np.pi * SPEED_OF_LIGHT_M_PER_S * 1e9 / w
        return float(CRYSTAL.n_e(lam_nm, tc)) * w / SPEED_OF_LIGHT_M_PER_S

    h = 2e12
    kpp = (-k(w0 + 2 * h) + 16 * k(w0 + h) - 30 * k(w0) + 16 * k(w0 - h) - k(w0 - 2 * h)) / (12 * h**2)
    assert 5e-26 < kpp < 2e-25  # normal GVD, ~100 fs^2/mm, at 1550 nm
    dk0 = float(CRYSTAL.delta_k_degenerate_per_m(tc))
    for om in (5e12, 1e13, 2e13):  # 4 .. 16 nm detuning
        quad_part = float(CRYSTAL.delta_k_detuning_per_m(om, tc)) - dk0
        # The relative size of the Omega^4 term here is < 1e-2.
        assert quad_part == pytest.approx(-kpp * om**2, rel=1e-2)


def test_opening_angle():
    t = np.array([-20.0, 0.0, 10.0, 20.0, T_DEG - 0.01])
    theta_ext = np.radians(CRYSTAL.opening_angle_deg(t))
    assert np.all(theta_ext > 0) and np.all(np.diff(theta_ext) < 0)
    np.testing.assert_array_equal(CRYSTAL.opening_angle_deg(np.array([T_DEG + 0.01, 30.0, 100.0])), 0.0)
    # Cone condition 2 k_s cos(theta_int) = k_p - K, with Snell back into the crystal.
    n_s = CRYSTAL.n_e(1550.0, t)
    theta_int = np.arcsin(np.sin(theta_ext) / n_s)
    k_s = CRYSTAL.wavenumber_per_m(1550.0, t)
    rhs = CRYSTAL.wavenumber_per_m(775.0, t) - CRYSTAL.grating_per_m(t)
    np.testing.assert_allclose(2 * k_s * np.cos(theta_int), rhs, rtol=0, atol=1e-3)
    # Small-angle form theta_int ~ sqrt(-Delta k0 / k_s): within 1 %.
    np.testing.assert_allclose(theta_int, np.sqrt(-CRYSTAL.delta_k_degenerate_per_m(t) / k_s), rtol=1e-2)
    # Magnitude: ~0.7 deg at 20 C (5 K below T_deg).
    assert 0.5 < float(CRYSTAL.opening_angle_deg(20.0)) < 1.0


# ------------------------------------------------------------------------ biphoton and spectrum
def test_biphoton_amplitude_real_and_unit_at_phase_matching():
    s, _ = CRYSTAL.collinear_wavelengths_nm(40.0)
    assert CRYSTAL.biphoton_amplitude(s, 40.0) == pytest.approx(1.0, abs=1e-9)
    amp = CRYSTAL.biphoton_amplitude(np.linspace(1200, 2100, 999), 40.0)
    assert np.isrealobj(amp) and np.max(np.abs(amp)) <= 1.0
    # Degenerate and exactly phase matched at T_deg.
    assert CRYSTAL.biphoton_amplitude(1550.0, T_DEG) == pytest.approx(1.0, abs=1e-12)


def test_spectrum_symmetric_in_frequency():
    # Signal <-> idler swap. Delta k cancels wave numbers of ~1e7 rad/m down to ~1e3, so
    # rounding leaves ~1e-9 rad/m differences: compare densities to 1e-8 absolute.
    om = np.linspace(0, CRYSTAL.window_detuning_rad_s, 101)
    np.testing.assert_allclose(CRYSTAL.spectral_density(om, 50.0), CRYSTAL.spectral_density(-om, 50.0), rtol=0, atol=1e-8)


@pytest.mark.parametrize("tc", [0.0, 25.0, T_DEG + 1.0, 40.0, 100.0])
def test_spectrum_stats_converge(tc):
    a = CRYSTAL.spectrum_stats(tc)
    b = CRYSTAL.spectrum_stats(tc, refine=3.0)
    # Doubling-and-more of the grid moves mode and FWHM by < 0.02 nm and mean/std by < 0.005 nm.
    assert abs(a["mode_nm"] - b["mode_nm"]) < 0.02
    assert abs(a["fwhm_nm"] - b["fwhm_nm"]) < 0.02
    assert abs(a["mean_nm"] - b["mean_nm"]) < 5e-3
    assert abs(a["std_nm"] - b["std_nm"]) < 5e-3


def test_spectrum_stats_physics():
    s, i = CRYSTAL.collinear_wavelengths_nm(60.0)
    stats = CRYSTAL.spectrum_stats(60.0)
    # Above T_deg the mode is the signal lobe (Jacobian 2 pi c / lam^2 favours short lam), within 1 nm.
    assert stats["mode_nm"] == pytest.approx(float(s), abs=1.0)
    # Lobe FWHM in Delta k is 4 * 1.3916 / L; mapped through d lam_s/d Delta k: within 3 %.
    h = 0.01
    slope = (CRYSTAL.delta_k_per_m(s + h, 60.0) - CRYSTAL.delta_k_per_m(s - h, 60.0)) / (2 * h)
    assert stats["fwhm_nm"] == pytest.approx(4 * 1.39156 / CRYSTAL.length_m / abs(float(slope)), rel=0.03)
    # Near degeneracy: FWHM ~ 135 nm, half-max where k'' Omega^2 L / 2 = 1.3916.
    at_deg = CRYSTAL.spectrum_stats(T_DEG)
    assert 120.0 < at_deg["fwhm_nm"] < 150.0
    assert at_deg["mean_nm"] > 1550.0  # lam is convex in omega: mean wavelength sits above 1550 nm


@settings(max_examples=30, deadline=None)
@given(st.floats(min_value=-20.0, max_value=120.0))
def test_spectrum_stats_finite_positive(tc):
    stats = CRYSTAL.spectrum_stats(tc)
    assert all(np.isfinite(v) and v > 0 for v in stats.values())
    lam_max = 1 / (1 / CRYSTAL.pump_nm - 1 / CRYSTAL.window_signal_min_nm)
    assert CRYSTAL.window_signal_min_nm <= stats["mode_nm"] <= lam_max


@settings(max_examples=40, deadline=None)
@given(st.floats(min_value=-40.0, max_value=160.0), st.floats(min_value=1210.0, max_value=2150.0))
def test_amplitude_bounded(tc, lam_nm):
    assert abs(float(CRYSTAL.biphoton_amplitude(lam_nm, tc))) <= 1.0


# ------------------------------------------------------------------------ brightness
@settings(max_examples=60, deadline=None)
@given(st.floats(min_value=-40.0, max_value=160.0))
def test_brightness_rel_bounded(tc):
    assert 0.0 <= CRYSTAL.brightness_rel(tc) <= 1.0 + 1e-9


def test_brightness_peak_and_fall():
    t_peak = CRYSTAL.peak_brightness_temperature_C()
    assert T_DEG < t_peak < T_DEG + 10.0
    assert CRYSTAL.brightness_rel(t_peak) == pytest.approx(1.0, abs=1e-9)
    # Analytic: B ~ F(x) = integral sinc^2(x - u^2) du, x = Delta k0 L / 2, maximal at x* ~ 0.92;
    # with Delta k0 ~ (dDk0/dT)(T - T_deg) that fixes T_peak - T_deg to within 0.1 K.
    u = np.linspace(0.0, 60.0, 600_001)
    xs = np.linspace(0.6, 1.3, 141)
    f = [np.trapezoid(np.sinc((x - u**2) / np.pi) ** 2, u) for x in xs]
    x_star = xs[int(np.argmax(f))]
    slope = (CRYSTAL.delta_k_degenerate_per_m(T_DEG + 1e-3) - CRYSTAL.delta_k_degenerate_per_m(T_DEG - 1e-3)) / 2e-3
    assert t_peak - T_DEG == pytest.approx(x_star / (slope * CRYSTAL.length_m / 2), abs=0.1)
    # Below T_deg: what the 1-D equations give is 0.26 at T_deg - 5 K and 0.03 at T_deg - 10 K.
    assert 0.15 < CRYSTAL.brightness_rel(T_DEG - 5.0) < 0.35
    assert CRYSTAL.brightness_rel(T_DEG - 10.0) < 0.10
    # Above: slow fall ~ (T - T_deg)^-1/2 (lobe weight ~ 1/|d Delta k/d Omega|): within 10 %.
    ratio = CRYSTAL.brightness_rel(T_DEG + 60.0) / CRYSTAL.brightness_rel(T_DEG + 15.0)
    assert ratio == pytest.approx(0.5, rel=0.1)


def test_temperature_acceptance():
    # Without a filter the slow tail above T_deg makes the FWHM ~20 K.
    acc = CRYSTAL.temperature_acceptance_K()
    assert 15.0 < acc < 25.0
    assert CRYSTAL.brightness_rel(CRYSTAL.peak_brightness_temperature_C() + acc / 2) < 1.0
    # A 2 nm filter at degeneracy leaves the SHG-like sinc^2(Delta k0 L/2) acceptance:
    # FWHM = 2 * 2 * 1.39156 / (L dDk0/dT), within 1 %.
    narrow = Crystal(filter_fwhm_nm=2.0)
    slope = (CRYSTAL.delta_k_degenerate_per_m(T_DEG + 1e-3) - CRYSTAL.delta_k_degenerate_per_m(T_DEG - 1e-3)) / 2e-3
    assert narrow.temperature_acceptance_K() == pytest.approx(4 * 1.39156 / (CRYSTAL.length_m * slope), rel=0.01)
    assert narrow.peak_brightness_temperature_C() == pytest.approx(T_DEG, abs=0.05)


def test_filter_modes_and_validation():
    singles = Crystal(filter_fwhm_nm=40.0)
    pairs = Crystal(filter_fwhm_nm=40.0, filter_counts="pairs")
    unfiltered = Crystal()
    for tc in (25.0, 28.0, 35.0):
        b_s, b_p, b_u = (float(c.brightness_raw(tc)) for c in (singles, pairs, unfiltered))
        assert b_p <= b_s <= b_u
    with pytest.raises(ValueError):
        Crystal(filter_counts="both")
    with pytest.raises(ValueError):
        Crystal(filter_fwhm_nm=0.0)


def test_brightness_table_accuracy_and_speed():
    rng = np.random.default_rng(1)
    t = rng.uniform(*TABLE_RANGE_C, 40)
    b_max = float(CRYSTAL.brightness_raw(CRYSTAL.peak_brightness_temperature_C()))
    np.testing.assert_allclose(CRYSTAL.brightness_rel(t), CRYSTAL.brightness_raw(t) / b_max, rtol=0, atol=1e-6)
    CRYSTAL.brightness_rel(30.0)
    start = time.perf_counter()
    for k in range(200):
        CRYSTAL.brightness_rel(20.0 + 0.1 * k)
    assert (time.perf_counter() - start) / 200 < 5e-3
    # Outside the table: direct quadrature, continuous with the table at its edge.
    edge = TABLE_RANGE_C[1]
    assert CRYSTAL.brightness_rel(edge + 1e-9) == pytest.approx(CRYSTAL.brightness_rel(edge), abs=1e-6)


# ------------------------------------------------------------------------ characterisation
def test_crystal_table():
    t = np.arange(0.0, 100.0 + 0.25, 0.5)
    start = time.perf_counter()
    table = crystal_table(Crystal(length_m=0.0100001), t)  # a fresh crystal: no cached table
    assert time.perf_counter() - start < 5.0
    assert isinstance(table, pd.DataFrame)
    assert (
        list(table.columns)
        == list(TABLE_COLUMNS)
        == [
            "temperature_C",
            "delta_k_per_m",
            "signal_nm",
            "idler_nm",
            "opening_angle_deg",
            "spectrum_mean_nm",
            "spectrum_mode_nm",
            "spectrum_std_nm",
            "spectrum_fwhm_nm",
            "brightness_rel",
        ]
    )
    assert len(table) == 201
    t_deg = Crystal(length_m=0.0100001).degeneracy_temperature_C()
    below = table["temperature_C"] < t_deg
    assert table.loc[below, "signal_nm"].isna().all() and table.loc[~below, "signal_nm"].notna().all()
    assert (table.loc[~below, "opening_angle_deg"] == 0).all() and (table.loc[below, "opening_angle_deg"] > 0).all()
    assert table[["spectrum_mean_nm", "spectrum_mode_nm", "spectrum_std_nm", "spectrum_fwhm_nm", "brightness_rel"]].notna().all().all()


def test_plot_crystal_writes_pngs(tmp_path):
    table = crystal_table(CRYSTAL, np.arange(0.0, 100.0 + 0.25, 2.0))
    paths = plot_crystal(CRYSTAL, table, tmp_path)
    names = sorted(p.name for p in paths)
    assert names == ["crystal_biphoton.png", "crystal_spectrum_brightness.png", "crystal_wavelengths_angle_dk.png"]
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


# ------------------------------------------------------------------------ focused collection
LOOSE = Crystal(pump_waist_um=2000.0 / 2**0.5, signal_waist_um=2000.0, idler_waist_um=2000.0)


def _gaussian_mode(r_um, z_um, w0_um, k_per_um, conjugate):
    """A Gaussian mode's transverse profile at depth z, 1/(1 + i z/zR) exp(-r^2 / (w0^2 (1 + i z/zR)))
    (the slowly varying envelope of exp(i(kz - wt)); Siegman, Lasers, 1986, ch. 17)."""
    q = 1 + 1j * z_um / (k_per_um * w0_um**2 / 2)
    q = np.conj(q) if conjugate else q
    return np.exp(-(r_um**2) / (w0_um**2 * q)) / q


def test_overlap_weight_is_the_transverse_overlap_of_the_three_modes():
    """S/P(u) against a direct radial quadrature of E_p E_s* E_i* at depth z = u L/2."""
    from scipy.integrate import quad

    cr = Crystal(pump_waist_um=14.0, signal_waist_um=22.0, idler_waist_um=18.0)
    t = cr.period_ref_C
    k_p = float(cr.wavenumber_per_m(cr.pump_nm, t)) * 1e-6
    k_s = float(cr.wavenumber_per_m(cr.degenerate_nm, t)) * 1e-6
    s = 1 / 14.0**2 + 1 / 22.0**2 + 1 / 18.0**2
    for u in (-1.0, -0.3, 0.0, 0.55, 1.0):
        z = u * cr.length_m * 1e6 / 2

        def integrand(r, part):
            v = _gaussian_mode(r, z, 14.0, k_p, False) * _gaussian_mode(r, z, 22.0, k_s, True) * _gaussian_mode(r, z, 18.0, k_s, True) * 2 * np.pi * r
            return v.real if part == 0 else v.imag

        direct = complex(quad(integrand, 0, 200, args=(0,), limit=200)[0], quad(integrand, 0, 200, args=(1,), limit=200)[0])
        # The model's weight is S/P = S/pi x (the overlap).
        assert cr._overlap_weight(np.array([u]))[0] == pytest.approx(direct * s / np.pi, rel=1e-7)


def test_boyd_kleinman_optimum():
    """Equal focusing: h(xi) = xi max_x |G(x)|^2 is Boyd & Kleinman's focusing function (J. Appl.
    Phys. 39, 3597 (1968), Fig. 2, no walk-off): largest at xi = 2.84 where h = 1.068, at
    sigma = Delta k z_R = 0.57 (our mismatch has the opposite sign of their SHG one). The rate
    into the fibres per unit frequency is proportional to h (Bennink 2010, Sec. IV)."""
    from scipy.optimize import minimize_scalar

    def h(xi):
        cr = CRYSTAL.optimally_focused(xi)
        res = minimize_scalar(lambda x: -(abs(cr.focused_amplitude(np.array([x]))[0]) ** 2), bounds=(-4, 0), method="bounded", options={"xatol": 1e-6})
        return xi * -res.fun, res.x / xi

    h_opt, sigma = h(2.84)
    assert h_opt == pytest.approx(1.068, abs=0.003)
    assert sigma == pytest.approx(-0.57, abs=0.02)
    assert h(2.4)[0] < h_opt and h(3.3)[0] < h_opt
    assert h(0.1)[0] == pytest.approx(0.1, rel=0.01)  # loose: h -> xi (all of the sinc^2 peak)


def test_loose_focusing_reduces_to_the_plane_wave_curve():
    """xi ~ 2e-4: the fibre-coupled brightness is the plane-wave sinc^2 curve (peak, FWHM, shape)."""
    assert max(LOOSE.focusing_parameters()) < 3e-4
    t = np.linspace(0.0, 80.0, 161)
    np.testing.assert_allclose(LOOSE.brightness_rel(t), CRYSTAL.brightness_rel(t), atol=1e-3)
    assert LOOSE.peak_brightness_temperature_C() == pytest.approx(CRYSTAL.peak_brightness_temperature_C(), abs=0.01)
    assert LOOSE.temperature_acceptance_K() == pytest.approx(CRYSTAL.temperature_acceptance_K(), abs=0.01)
    # |G|^2 - sinc^2 is first order in xi x (the Gouy phase across the crystal): < 2e-4 of the peak here.
    x = np.linspace(-30, 30, 601)
    np.testing.assert_allclose(np.abs(LOOSE.focused_amplitude(x)) ** 2, np.sinc(x / np.pi) ** 2, atol=2e-4)


def test_focused_table_matches_direct_quadrature():
    cr = Crystal(pump_waist_um=14.3, signal_waist_um=20.2, idler_waist_um=20.2)
    x = np.random.default_rng(3).uniform(-150, 150, 200)
    np.testing.assert_allclose(cr._phase_matching_density(x), np.abs(cr.focused_amplitude(x)) ** 2, atol=1e-9)
    far = np.array([-400.0, 250.0])  # outside the table: the direct quadrature itself
    np.testing.assert_allclose(cr._phase_matching_density(far), np.abs(cr.focused_amplitude(far)) ** 2, rtol=1e-12)


def _mp_amplitude(cr: Crystal, x: float) -> complex:
    """G(x) by mpmath at 17 digits, one tanh-sinh panel per 6 rad of x u (an independent library)."""
    import mpmath  # type: ignore[import-untyped]

    c0, c1, c2 = (complex(v) for v in cr._overlap_polynomial())
    with mpmath.workdps(17):
        f = lambda u: c0 / (c0 + c1 * u + c2 * u * u) * mpmath.exp(1j * x * u)  # noqa: E731
        return complex(0.5 * mpmath.quad(f, mpmath.linspace(-1, 1, int(abs(x) / 6) + 3)))


@pytest.mark.parametrize("waists", [(14.3, 20.2, 20.2), (15.0, 40.0, 25.0)], ids=["boyd-kleinman", "unequal"])
def test_far_from_phase_matching_the_amplitude_is_exact_and_cheap(waists):
    """Issue 24: a 100 mm crystal or a fast-expanding poling period needed |x| up to 2e5, where one
    Gauss-Legendre rule of |x| + 64 nodes took minutes (numpy's leggauss is n^2 in memory: 270 GB).
    Panels beyond 512 nodes and the endpoint series beyond |x| ~ 400 agree with mpmath to 1e-10."""
    cr = Crystal(pump_waist_um=waists[0], signal_waist_um=waists[1], idler_waist_um=waists[2])
    xs = np.array([300.0, -450.0, 401.0, -700.0])  # one rule, panels, and the series on both sides of its start
    ref = np.array([_mp_amplitude(cr, x) for x in xs])
    assert np.all(np.abs(cr.focused_amplitude(xs) - ref) < 1e-10 * np.abs(ref))
    t0 = time.process_time()
    g = cr.focused_amplitude(np.array([-2e5, 1e7, 3e4]))
    assert time.process_time() - t0 < 1.0
    # Far out, |G| ~ |f(1) e^{ix} - f(-1) e^{-ix}| / (2|x|) <= 1/|x| (the first term of the series).
    assert np.all(np.abs(g) <= 1.0 / np.abs([-2e5, 1e7, 3e4]))


def test_a_long_crystal_builds_its_tables_in_seconds():
    """The fuzz test's 100 mm crystal (the schema's longest): the brightness curve within a few seconds; its
    temperature acceptance scales ~1/L (Boyd, Nonlinear Optics, Sec. 2.9: 10x the length, ~1/10 the FWHM)."""
    t0 = time.process_time()
    long = Crystal(
        length_m=0.1, pump_waist_um=30.5 * 10**0.5, signal_waist_um=50.0 * 10**0.5, idler_waist_um=50.0 * 10**0.5
    )  # the same focusing xi = L / (k w^2) as the default
    base = Crystal(pump_waist_um=30.5, signal_waist_um=50.0, idler_waist_um=50.0)
    ratio = long.temperature_acceptance_K() / base.temperature_acceptance_K()
    assert time.process_time() - t0 < 30.0
    assert 0.07 < ratio < 0.13


def test_waists_all_or_none():
    with pytest.raises(ValueError, match="all three or none"):
        Crystal(pump_waist_um=30.0)
    with pytest.raises(ValueError, match="positive"):
        Crystal(pump_waist_um=30.0, signal_waist_um=0.0, idler_waist_um=30.0)
