"""Attitude and pointing (mission.orbit.attitude): the body frame, the array's cosine, the Sun's
distance, the faces' projected areas and view factors, against closed forms and quadratures."""

import math

import numpy as np
import pytest

from mission.constants import EARTH_MEAN_RADIUS_M
from mission.orbit.attitude import (
    ASTRONOMICAL_UNIT_M,
    array_cosine,
    body_axes,
    face_areas_towards_m2,
    nadir_in_body,
    plate_view_factor_to_sphere,
    projected_areas_m2,
    sun_distance_factor,
    sun_in_body,
)
from mission.orbit.config import OrbitConfig
from mission.orbit.track import compute_track
from mission.scenario import load_scenario


def _cap_quadrature(h, tilt, n=1500):
    """F of a plate to a sphere by brute force: (1/pi) of the projected solid angle of the Earth's
    disc, the directions inside the cone of half-angle asin(1/H) about nadir, weighted by max(0, cos)."""
    half = math.asin(1.0 / h)
    u = (np.arange(n) + 0.5) / n * half
    p = (np.arange(2 * n) + 0.5) / (2 * n) * 2 * np.pi
    uu, pp = np.meshgrid(u, p, indexing="ij")
    d = np.stack([np.sin(uu) * np.cos(pp), np.sin(uu) * np.sin(pp), np.cos(uu)], -1)
    c = np.clip(d @ np.array([math.sin(tilt), 0.0, math.cos(tilt)]), 0.0, None)
    return float((c * np.sin(uu)).sum() * (half / n) * (np.pi / n) / np.pi)


@pytest.mark.parametrize("h", [(6371 + 500) / 6371, 1.2, 2.0])
@pytest.mark.parametrize("tilt_deg", [0, 30, 60, 80, 90, 100, 120, 150])
def test_plate_view_factor_matches_a_direct_quadrature(h, tilt_deg):
    t = math.radians(tilt_deg)
    assert plate_view_factor_to_sphere(h, t) == pytest.approx(_cap_quadrature(h, t), abs=2e-6)


def test_view_factor_closed_forms():
    h = 1.1
    assert plate_view_factor_to_sphere(h, 0.0) == pytest.approx(1 / h**2, abs=1e-15)  # nadir plate
    assert plate_view_factor_to_sphere(h, math.pi) == 0.0  # zenith plate


@pytest.fixture(scope="module")
def dawn_dusk_track():
    sc = load_scenario("scenarios/dawn_dusk.yaml")
    return compute_track(sc.orbit, (), 6000.0, 60.0)


@pytest.fixture(scope="module")
def leo_track():
    return compute_track(OrbitConfig(), (), 6000.0, 60.0)


def test_nadir_frame_is_right_handed_and_points_down(leo_track):
    tr = leo_track
    axes = body_axes(tr.position_m, tr.velocity_m_s, tr.sun_position_m, "nadir")
    np.testing.assert_allclose(np.einsum("nij,nkj->nik", axes, axes), np.broadcast_to(np.eye(3), axes.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(axes), 1.0, atol=1e-12)
    np.testing.assert_allclose(nadir_in_body(axes, tr.position_m), np.tile([0.0, 0.0, 1.0], (len(tr), 1)), atol=1e-12)
    v_hat = tr.velocity_m_s / np.linalg.norm(tr.velocity_m_s, axis=1, keepdims=True)
    assert np.min(np.sum(axes[:, 0] * v_hat, axis=1)) > 0.9999  # +x along the velocity (e = 0.0014)


def test_one_axis_array_sees_cos_beta(dawn_dusk_track, leo_track):
    """A drive about the orbit normal: the Sun's incidence is beta (SMAD Sec. 11.4)."""
    for tr in (dawn_dusk_track, leo_track):
        axes = body_axes(tr.position_m, tr.velocity_m_s, tr.sun_position_m, "nadir")
        s = sun_in_body(axes, tr.position_m, tr.sun_position_m)
        # beta from the geocentric Sun, the cosine from the satellite's: they differ by the parallax, < 5e-5 rad
        np.testing.assert_allclose(array_cosine(s, "one_axis"), np.cos(np.radians(tr.beta_deg)), atol=1e-4)
        np.testing.assert_allclose(array_cosine(s, "two_axis"), 1.0)


def test_dawn_dusk_orbit_normal_array(dawn_dusk_track):
    """beta ~ -74 deg: the Sun is on the -h side, +y of the nadir frame; a body-fixed array there sees
    |sin beta| = 0.96, one on the other side nothing, one on the zenith face cos(zenith angle)."""
    tr = dawn_dusk_track
    axes = body_axes(tr.position_m, tr.velocity_m_s, tr.sun_position_m, "nadir")
    s = sun_in_body(axes, tr.position_m, tr.sun_position_m)
    beta = np.radians(tr.beta_deg)
    assert np.all(beta < np.radians(-70))
    np.testing.assert_allclose(array_cosine(s, "fixed", (0, 1, 0)), np.abs(np.sin(beta)), atol=1e-4)
    assert np.all(array_cosine(s, "fixed", (0, -1, 0)) == 0.0)
    assert array_cosine(s, "fixed", (0, 1, 0)).mean() > 3 * array_cosine(s, "one_axis").mean()


def test_sun_pointing_puts_the_sun_on_the_zenith_face(leo_track):
    tr = leo_track
    axes = body_axes(tr.position_m, tr.velocity_m_s, tr.sun_position_m, "sun")
    s = sun_in_body(axes, tr.position_m, tr.sun_position_m)
    np.testing.assert_allclose(s, np.tile([0.0, 0.0, -1.0], (len(tr), 1)), atol=1e-12)
    np.testing.assert_allclose(array_cosine(s, "fixed", (0, 0, -1)), 1.0, atol=1e-12)
    n = nadir_in_body(axes, tr.position_m)
    assert np.all(np.abs(n[:, 1]) < 1e-12) and np.all(n[:, 0] >= 0)  # nadir in the x-z plane, on +x


def test_sun_distance_factor_is_the_inverse_square_law():
    sun = np.array([[ASTRONOMICAL_UNIT_M * 1.0167, 0.0, 0.0], [0.0, ASTRONOMICAL_UNIT_M * 0.9833, 0.0]])
    sat = np.zeros((2, 3))
    np.testing.assert_allclose(sun_distance_factor(sat, sun), [1 / 1.0167**2, 1 / 0.9833**2], rtol=1e-14)


def test_projected_area_of_a_box():
    """A box seen along a diagonal: each of the three lit faces projects A cos(54.7 deg) = A / sqrt 3."""
    faces = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])  # +x, -x, +y, -y, +z, -z
    d = np.array([[1.0, -1.0, 1.0]]) / math.sqrt(3)
    assert projected_areas_m2(d, faces)[0] == pytest.approx((1.0 + 4.0 + 5.0) / math.sqrt(3), rel=1e-14)
    assert projected_areas_m2(np.array([[0.0, 0.0, -1.0]]), faces)[0] == pytest.approx(6.0)


def test_face_areas_towards_the_earth_nadir_pointing(leo_track):
    """Nadir-pointing at ~500 km: the nadir face sees (R/r)^2, the four side faces the tilted-plate F
    at 90 deg, the zenith face nothing."""
    tr = leo_track
    axes = body_axes(tr.position_m, tr.velocity_m_s, tr.sun_position_m, "nadir")
    r = np.linalg.norm(tr.position_m, axis=1)
    faces = np.array([0.2, 0.2, 0.2, 0.2, 0.3, 0.5])
    _, earth = face_areas_towards_m2(faces, sun_in_body(axes, tr.position_m, tr.sun_position_m), nadir_in_body(axes, tr.position_m), r, EARTH_MEAN_RADIUS_M)
    h = r / EARTH_MEAN_RADIUS_M
    side = np.array([plate_view_factor_to_sphere(x, math.pi / 2) for x in h])
    np.testing.assert_allclose(earth, 0.3 / h**2 + 0.8 * side, rtol=1e-10)
