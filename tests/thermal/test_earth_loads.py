"""Albedo and Earth IR by geometry: the view factor against the plate-to-sphere formula, the
albedo integral against its analytic limits, and the orbit-mean albedo of the shipped
geometries against an independent numerical integral over the visible sunlit cap."""

import math
from pathlib import Path

import numpy as np
import pytest

from mission.engine.orbitdata import orbit_data
from mission.orbit.track import compute_track
from mission.scenario import load_scenario
from mission.schema import parse
from mission.thermal import EnvironmentLoads, ThermalConfig
from mission.thermal.earth_loads import (
    EARTH_MEAN_RADIUS_M,
    albedo_view_factor,
    albedo_view_factor_cap,
    nadir_view_factor,
)

R = EARTH_MEAN_RADIUS_M
one_percent = 0.01


@pytest.mark.parametrize(
    "altitude_km, golden",
    [
        # (R/(R+h))^2 with R = 6371 km (Gilmore 2002, ch. 2): the 0.88 at 420 km, 0.81 at 700 km.
        (420.0, 0.880),
        (500.0, 0.860),
        (700.0, 0.812),
        (35786.0, 0.0227),
    ],
)
def test_view_factor_is_the_plate_to_sphere_formula(altitude_km, golden):
    h = altitude_km * 1e3
    assert nadir_view_factor(h) == pytest.approx(golden, abs=5e-4)
    # The cap quadrature without the sunlit factor integrates the same view factor.
    assert float(albedo_view_factor_cap(0.0, h, sunlit_only=False)) == pytest.approx((R / (R + h)) ** 2, rel=1e-9)


def test_albedo_near_the_ground_is_the_cosine_of_the_zenith():
    # At h -> 0 the plate sees a flat, uniformly lit ground: K -> cos(zeta) (Lambert).
    zen = np.radians([0.0, 30.0, 60.0, 85.0])
    assert albedo_view_factor_cap(zen, 1e3) == pytest.approx(np.cos(zen), abs=2e-3)
    assert float(albedo_view_factor_cap(math.radians(120.0), 1e3)) == pytest.approx(0.0, abs=1e-6)


def test_cap_integral_matches_a_brute_force_quadrature_of_its_definition():
    """K from the definition (module doc) on a dense 2-D grid, terminator zeniths included, against the
    closed-form azimuth: within 1e-6 (the dense grid's own error near the kink is ~1e-7)."""
    h = 500e3
    r = R + h
    lam0 = math.acos(R / r)
    x, w = np.polynomial.legendre.leggauss(300)
    lam, w_lam = 0.5 * lam0 * (x + 1.0), 0.5 * lam0 * w
    n_phi = 6000
    phi = (np.arange(n_phi) + 0.5) * (2 * math.pi / n_phi)
    d2 = r * r + R * R - 2 * r * R * np.cos(lam)
    geometry = (r * np.cos(lam) - R) * (r - R * np.cos(lam)) / d2**2 * R * R * np.sin(lam) * w_lam / math.pi
    for zen_deg in (0.0, 45.0, 80.0, 90.0, 100.0, 110.0, 125.0):
        z = math.radians(zen_deg)
        cos_zeta = np.outer(np.sin(lam), np.cos(phi)) * math.sin(z) + (np.cos(lam) * math.cos(z))[:, None]
        brute = float(geometry @ np.maximum(cos_zeta, 0.0).sum(axis=1)) * (2 * math.pi / n_phi)
        assert float(albedo_view_factor_cap(z, h)) == pytest.approx(brute, abs=1e-6), zen_deg
    zen = np.radians(np.linspace(0.0, 180.0, 73))  # and the 96 rings have converged
    assert np.max(np.abs(albedo_view_factor_cap(zen, h) - albedo_view_factor_cap(zen, h, n_ring=384))) < 1e-6


@pytest.mark.parametrize("phase_deg", [0.0, 60.0])
def test_far_albedo_is_the_lambert_sphere_phase_law(phase_deg):
    # A distant observer sees a Lambert sphere with irradiance (2/3) a S (R/r)^2 Phi(alpha),
    # Phi = (sin a + (pi - a) cos a)/pi (Russell 1916; de Pater & Lissauer, Planetary
    # Sciences, sec. 4.1); the sub-satellite solar zenith is the phase angle. At r = 100 R the
    # finite distance changes K by < 1 %.
    a = math.radians(phase_deg)
    h = 99.0 * R
    phi = (math.sin(a) + (math.pi - a) * math.cos(a)) / math.pi
    assert float(albedo_view_factor_cap(a, h)) == pytest.approx(2 / 3 * nadir_view_factor(h) * phi, rel=one_percent)


def _fibonacci_sphere(n: int) -> np.ndarray:
    """n nearly uniform unit vectors (golden-angle spiral; Gonzalez, Math. Geosci. 42, 49, 2010)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    rho = np.sqrt(1.0 - z * z)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)


def lattice_albedo_view_factor(position_m: np.ndarray, sun_m: np.ndarray, n: int = 50_000) -> np.ndarray:
    """K by brute force: sum over a uniform lattice on the whole globe, in the track's own
    frame, of max(0, cos zeta) cos(beta_e) cos(beta_p) / (pi d^2) dA over visible points.

    Independent of the code under test: no cap parametrisation, no reduction to (h, zeta).
    """
    ground = _fibonacci_sphere(n)  # unit normals of the ground points
    dA = 4.0 * math.pi * R * R / n
    out = np.empty(len(position_m))
    for i, (r, s) in enumerate(zip(position_m, sun_m)):
        d = r - R * ground  # ground point -> satellite
        dist = np.linalg.norm(d, axis=-1)
        cos_e = np.einsum("ij,ij->i", ground, d) / dist
        cos_p = np.einsum("ij,j->i", d, r / np.linalg.norm(r)) / dist  # nadir plate: normal -r
        cos_sun = ground @ (s / np.linalg.norm(s))
        ok = (cos_e > 0) & (cos_sun > 0)
        out[i] = np.sum(cos_sun[ok] * cos_e[ok] * cos_p[ok] / dist[ok] ** 2) * dA / math.pi
    return out


@pytest.mark.parametrize("name", ["leo", "iss_like", "dawn_dusk"])
def test_orbit_mean_albedo_matches_an_independent_cap_integral(name):
    sc = load_scenario(Path("scenarios") / f"{name}.yaml")
    step_s = 180.0
    period_s = compute_track(sc.orbit, (), 600.0, 60.0).period_s
    orbit = orbit_data(sc.orbit, (), period_s, step_s)  # the engine's own geometry
    track = compute_track(sc.orbit, (), period_s, step_s)
    reference = lattice_albedo_view_factor(track.position_m, track.sun_position_m)
    cfg = sc.thermal
    loads = EnvironmentLoads.from_geometry(orbit.t_s, orbit.sunlit_fraction, orbit.albedo_view_factor, orbit.earth_view_factor, cfg)
    st, env = cfg.structure, cfg.environment
    per_K_W = st.absorptivity * env.solar_constant_W_per_m2 * env.albedo_fraction * st.earth_facing_area_m2
    reference_W = per_K_W * np.mean(reference[:-1])  # uniform grid: the mean over one period
    model_W = float(np.mean(loads.albedo_W[:-1]))
    # The issue asks for 10 %; they agree to < 1e-4 of F per sample with 50 k lattice points.
    assert model_W == pytest.approx(reference_W, rel=one_percent)
    assert np.max(np.abs(orbit.albedo_view_factor - reference)) < 1e-3  # per sample, 0.1 % of F
    # The old model (full albedo whenever sunlit, F = 0.86) fails the same reference.
    old_W = per_K_W * 0.86 * float(np.mean(orbit.sunlit_fraction[:-1]))
    assert old_W > 1.5 * reference_W


def test_fixed_view_factor_scales_albedo_and_ir_together():
    free = parse(ThermalConfig, {}, "thermal")
    fixed = parse(ThermalConfig, {"environment": {"earth_view_factor": 0.43}}, "thermal")
    t = np.array([0.0, 60.0])
    a = EnvironmentLoads.from_geometry(t, [1.0, 0.0], [0.6, 0.2], [0.86, 0.86], free)
    b = EnvironmentLoads.from_geometry(t, [1.0, 0.0], [0.6, 0.2], [0.86, 0.86], fixed)
    assert b.albedo_W == pytest.approx(a.albedo_W / 2) and b.earth_ir_W == pytest.approx(a.earth_ir_W / 2)
    assert b.solar_W == pytest.approx(a.solar_W)
    # Loads at any time: linear between samples.
    assert a.absorbed_W(30.0) == pytest.approx(0.5 * (a.absorbed_W(0.0) + a.absorbed_W(60.0)))


def test_no_earth_in_view_gives_no_albedo_and_no_ir_not_nan():
    # environment.earth_view_factor = 0 (issue 24's fuzz: NaN reached the crystal): Q_albedo and Q_IR are
    # both proportional to sum_i A_i F_i (Gilmore 2002, ch. 2), so F = 0 is 0 W of each, and the sun stays.
    none = parse(ThermalConfig, {"environment": {"earth_view_factor": 0.0}}, "thermal")
    free = parse(ThermalConfig, {}, "thermal")
    t = np.array([0.0, 60.0])
    a = EnvironmentLoads.from_geometry(t, [1.0, 0.0], [0.6, 0.2], [0.86, 0.86], free)
    b = EnvironmentLoads.from_geometry(t, [1.0, 0.0], [0.6, 0.2], [0.86, 0.86], none)
    assert list(b.albedo_W) == [0.0, 0.0] and list(b.earth_ir_W) == [0.0, 0.0]
    assert b.solar_W == pytest.approx(a.solar_W) and a.solar_W[0] > 1.0


def test_tabulated_albedo_view_factor_matches_the_direct_quadrature():
    # The tabulated K against the direct cap quadrature at random geometries: < 1e-4.
    rng = np.random.default_rng(3)
    alt = rng.uniform(400e3, 450e3, 12)
    zen = rng.uniform(0.0, math.pi, 12)
    pos = np.stack([np.zeros(12), np.zeros(12), R + alt], axis=-1)
    sun = np.stack([np.sin(zen), np.zeros(12), np.cos(zen)], axis=-1) * 1.5e11
    direct = np.array([float(albedo_view_factor_cap(z, h)) for z, h in zip(zen, alt)])
    assert albedo_view_factor(pos, sun) == pytest.approx(direct, abs=1e-4)
