"""Shadow geometry, beta angle and the cylindrical eclipse formula, in plain numpy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mission.constants import EARTH_RADIUS_M, SUN_RADIUS_M
from mission.orbit.geometry import (
    beta_angle_deg,
    enu_basis,
    enu_elevation_deg,
    raan_for_beta_deg,
    shadow_angles_rad,
    sunlit_fraction,
    topocentric_enu_m,
    visible_disc_fraction,
)

from .analytic import cylindrical_eclipse_fraction

AU_M = 1.495978707e11  # IAU 2012 Resolution B2
SUN_M = np.array([AU_M, 0.0, 0.0])
LEO_RADIUS_M = EARTH_RADIUS_M + 500e3


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def test_full_sunlight_far_from_the_shadow():
    # On the day side, and at the terminator (90 deg from the Sun), the whole disc is visible.
    for direction in ([1, 0, 0], [0, 1, 0], [0, 0, -1], [0.3, -0.9, 0.2]):
        assert sunlit_fraction(LEO_RADIUS_M * _unit(direction), SUN_M) == 1.0


def test_umbra_on_the_anti_sun_axis():
    assert sunlit_fraction(np.array([-LEO_RADIUS_M, 0.0, 0.0]), SUN_M) == 0.0
    # The umbra cone ends ~1.38 million km behind the Earth: beyond it only an annulus of Sun hides.
    far = sunlit_fraction(np.array([-2.0e9, 0.0, 0.0]), SUN_M)
    assert 0.0 < far < 1.0


def _across_the_shadow_edge(n: int = 4001) -> np.ndarray:
    """Positions on a 500 km circular orbit (beta = 0) through the shadow entry, (n, 3) [m]."""
    # The cylinder edge is at sin(theta) = R / r behind the terminator; sweep +-0.5 deg around it.
    edge = math.pi - math.asin(EARTH_RADIUS_M / LEO_RADIUS_M)
    theta = np.linspace(edge - math.radians(0.5), edge + math.radians(0.5), n)
    return LEO_RADIUS_M * np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], axis=-1)


def test_monotone_across_the_penumbra():
    nu = sunlit_fraction(_across_the_shadow_edge(), SUN_M)
    assert isinstance(nu, np.ndarray)  # positions in, one fraction each out
    assert nu[0] == 1.0 and nu[-1] == 0.0
    assert np.all(np.diff(nu) <= 0.0)
    partial = (nu > 0) & (nu < 1)
    # The penumbra spans 2 a / (d c / d theta); with d c/d theta = 1 at beta = 0 that is the Sun's
    # apparent diameter, 2 asin(R_sun / 1 AU) = 0.533 deg, here sampled every 0.00025 deg.
    span_deg = np.count_nonzero(partial) * (1.0 / 4000)
    assert abs(span_deg - math.degrees(2 * math.asin(SUN_RADIUS_M / AU_M))) < 0.002


def test_half_penumbra_sits_on_the_cylinder_edge():
    # Where the Earth's limb crosses the Sun's centre (c = b) half the disc is hidden. The line
    # from there to the Sun's centre grazes the limb while leaning 4.3e-5 rad (R / 1 AU) off the
    # axis, so 2,600 km behind the terminator it sits ~110 m outside the R_earth cylinder:
    # ~0.02 s of orbit time, which is why threshold 0.5 matches the cylinder.
    positions = _across_the_shadow_edge(200001)
    nu = sunlit_fraction(positions, SUN_M)
    half = positions[np.argmin(np.abs(nu - 0.5))]
    assert 0.0 < math.hypot(half[1], half[2]) - EARTH_RADIUS_M < 150.0  # 150 m
    assert half[0] < 0


positions = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1), st.floats(EARTH_RADIUS_M + 100e3, 5e8)).filter(lambda p: math.hypot(*p[:3]) > 1e-3)


@settings(max_examples=300, deadline=None)
@given(sat=positions, sun=positions)
def test_sunlit_fraction_is_always_in_unit_interval(sat, sun):
    r = sat[3] * _unit(sat[:3])
    s = AU_M * _unit(sun[:3])
    nu = sunlit_fraction(r, s)
    assert 0.0 <= nu <= 1.0


@settings(max_examples=200, deadline=None)
@given(a=st.floats(1e-4, 0.1), b=st.floats(0.05, 1.5), c=st.lists(st.floats(0.0, math.pi), min_size=2, max_size=20))
def test_visible_fraction_grows_with_separation(a, b, c):
    c = np.sort(np.array(c))
    nu = visible_disc_fraction(a, b, c)
    assert isinstance(nu, np.ndarray)
    assert np.all((nu >= 0) & (nu <= 1))
    assert np.all(np.diff(nu) >= -1e-12)
    # The scalar fast path (used by the root finders) agrees with the array path.
    assert [visible_disc_fraction(a, b, float(x)) for x in c] == pytest.approx(nu.tolist(), abs=1e-12)


def test_visible_fraction_handles_arrays_of_positions():
    r = np.array([[LEO_RADIUS_M, 0, 0], [-LEO_RADIUS_M, 0, 0], [0, LEO_RADIUS_M, 0]])
    nu = sunlit_fraction(r, SUN_M)
    assert isinstance(nu, np.ndarray) and nu.tolist() == [1.0, 0.0, 1.0]
    a, b, c = shadow_angles_rad(r, SUN_M)
    assert a.shape == b.shape == c.shape == (3,)
    # The Earth's apparent radius from 500 km: asin(6378 / 6878) = 68.0 deg.
    assert math.isclose(b[0], math.asin(EARTH_RADIUS_M / LEO_RADIUS_M), rel_tol=1e-12)


def test_beta_angle_of_simple_planes():
    r, v = np.array([LEO_RADIUS_M, 0, 0]), np.array([0, 7600.0, 0])  # orbit normal +z
    assert beta_angle_deg(r, v, SUN_M) == 0.0
    assert math.isclose(beta_angle_deg(r, v, np.array([0, 0, AU_M])), 90.0)
    tilted = AU_M * np.array([math.cos(math.radians(30)), 0, math.sin(math.radians(30))])
    assert math.isclose(beta_angle_deg(r, v, tilted), 30.0)


def test_cylindrical_eclipse_fraction_textbook_values():
    # At beta = 0, sqrt(h^2 + 2Rh) / (R + h) = cos(asin(R / (R + h))): the shadow half-angle seen
    # from the Earth's centre is asin(R / (R + h)), so f = asin(R / (R + h)) / pi (Rickman, TFAWS).
    h = 500e3
    expected = math.asin(EARTH_RADIUS_M / LEO_RADIUS_M) / math.pi
    assert math.isclose(cylindrical_eclipse_fraction(h, 0.0), expected, rel_tol=1e-12)
    # ISS-like 420 km: 38.7 % of a 92.6 min orbit, 35.9 min (the classic "~36 min" maximum).
    assert math.isclose(cylindrical_eclipse_fraction(420e3, 0.0), 0.3875, abs_tol=5e-4)
    # No eclipse beyond beta* = asin(R / (R + h)) = 68.02 deg at 500 km.
    beta_star = math.degrees(math.asin(EARTH_RADIUS_M / (EARTH_RADIUS_M + h)))
    assert math.isclose(beta_star, 68.02, abs_tol=0.01)
    assert cylindrical_eclipse_fraction(h, beta_star + 0.01) == 0.0
    assert cylindrical_eclipse_fraction(h, -(beta_star + 0.01)) == 0.0
    assert cylindrical_eclipse_fraction(h, 90.0) == 0.0
    assert 0 < cylindrical_eclipse_fraction(h, beta_star - 0.5) < 0.1
    f = cylindrical_eclipse_fraction(h, np.array([0.0, 30.0, 60.0]))
    assert isinstance(f, np.ndarray) and f.shape == (3,) and np.all(np.diff(f) < 0)


def test_raan_for_beta_reaches_the_requested_beta():
    inc = 97.4
    for beta in (-60.0, 0.0, 30.0, 60.0):
        raan = raan_for_beta_deg(inc, beta, sun_ra_deg=60.0, sun_dec_deg=20.0)
        i, o = math.radians(inc), math.radians(raan)
        normal = np.array([math.sin(i) * math.sin(o), -math.sin(i) * math.cos(o), math.cos(i)])
        sun = np.array(
            [math.cos(math.radians(20)) * math.cos(math.radians(60)), math.cos(math.radians(20)) * math.sin(math.radians(60)), math.sin(math.radians(20))]
        )
        assert math.isclose(math.degrees(math.asin(normal @ sun)), beta, abs_tol=1e-9)


def test_elevation_of_a_satellite_overhead_and_on_the_horizon():
    # The track's path: the station's east/north/up axes, the topocentric vector, its elevation.
    lat, lon = 40.0, 117.0
    basis = enu_basis(lat, lon)
    up = basis[2]
    station = 6.37e6 * up
    overhead = topocentric_enu_m((station + 500e3 * up)[None, :], station, basis)
    assert math.isclose(float(enu_elevation_deg(overhead)[0]), 90.0)
    east = np.array([-math.sin(math.radians(lon)), math.cos(math.radians(lon)), 0.0])
    np.testing.assert_allclose(basis[0], east, atol=1e-15)
    horizon = topocentric_enu_m((station + 1e6 * east)[None, :], station, basis)
    assert abs(float(enu_elevation_deg(horizon)[0])) < 1e-9
    # 30 degrees up, towards the north: atan2(sin 30, cos 30).
    north = basis[1]
    slant = topocentric_enu_m((station + 1e6 * (math.cos(math.radians(30)) * north + 0.5 * up))[None, :], station, basis)
    assert math.isclose(float(enu_elevation_deg(slant)[0]), 30.0, abs_tol=1e-9)


def test_geodetic_from_fixed_matches_skyfield_on_sgp4_positions():
    # Independent library: skyfield's wgs84.geographic_position_of on the same SGP4 positions (a day of a
    # polar LEO: every latitude), against our conversion of their ITRS coordinates.
    from skyfield.api import wgs84
    from skyfield.framelib import itrs

    from mission.orbit.ephemeris import load_timescale, satellite_from_config, start_time
    from mission.orbit.geometry import geodetic_from_fixed
    from mission.scenario import load_scenario

    cfg = load_scenario("scenarios/smoke.yaml").orbit
    sat = satellite_from_config(cfg)
    t0 = start_time(cfg, sat)
    t = load_timescale().tt_jd(t0.whole, t0.tt_fraction + np.linspace(0.0, 1.0, 500))
    geo = sat.at(t)
    lat, lon, height = geodetic_from_fixed(geo.frame_xyz(itrs).m.T)
    ref = wgs84.geographic_position_of(geo)
    np.testing.assert_allclose(lat, ref.latitude.degrees, rtol=0, atol=1e-9)  # deg (~0.1 mm on the ground)
    np.testing.assert_allclose(lon, ref.longitude.degrees, rtol=0, atol=1e-9)
    np.testing.assert_allclose(height, ref.elevation.m, rtol=0, atol=1e-3)  # m
    assert lat.min() < -80 and lat.max() > 80  # the test covers high latitudes, where the iteration matters


def test_geodetic_from_fixed_of_points_on_the_ellipsoid():
    # Analytic: the equator at height h is (a + h, 0, 0); a pole at height h is (0, 0, b + h), b = a (1 - f).
    from mission.constants import WGS84_INVERSE_FLATTENING
    from mission.orbit.geometry import geodetic_from_fixed

    b = EARTH_RADIUS_M * (1.0 - 1.0 / WGS84_INVERSE_FLATTENING)
    lat, lon, h = geodetic_from_fixed(np.array([[EARTH_RADIUS_M + 5e5, 0.0, 0.0], [0.0, 0.0, b + 5e5], [0.0, -(EARTH_RADIUS_M + 1e3), 0.0]]))
    np.testing.assert_allclose(lat, [0.0, 90.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(lon[[0, 2]], [0.0, -90.0], atol=1e-12)
    np.testing.assert_allclose(h, [5e5, 5e5, 1e3], atol=1e-6)
