"""Orbit geometry in plain numpy: Earth's shadow with penumbra, beta angle, elevation.

Vectors are in metres, with xyz on the last axis: a single vector has shape ``(3,)``, a
time series ``(N, 3)``. Angles carry their unit in their name.
"""

from __future__ import annotations

import math

import numpy as np

from ..constants import EARTH_RADIUS_M, SUN_RADIUS_M, WGS84_INVERSE_FLATTENING

__all__ = [
    "shadow_angles_rad",
    "visible_disc_fraction",
    "sunlit_fraction",
    "beta_angle_deg",
    "raan_for_beta_deg",
    "enu_elevation_deg",
    "enu_basis",
    "topocentric_enu_m",
    "geodetic_from_fixed",
]


def _norm(v: np.ndarray) -> np.ndarray:
    return np.sqrt(np.sum(v * v, axis=-1))


def _angle_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The angle between two vectors [rad], via atan2 so that it stays accurate near 0 and pi."""
    cross = _norm(np.cross(u, v))
    dot = np.sum(u * v, axis=-1)
    return np.arctan2(cross, dot)


def shadow_angles_rad(
    sat_pos_m: np.ndarray,
    sun_pos_m: np.ndarray,
    earth_radius_m: float = EARTH_RADIUS_M,
    sun_radius_m: float = SUN_RADIUS_M,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three angles of the eclipse geometry as seen from the satellite.

    Montenbruck & Gill, *Satellite Orbits* (Springer 2000), Sec. 3.4.2, eqs. 3.85-3.86:
    ``a = asin(R_sun / |s - r|)`` (apparent radius of the Sun), ``b = asin(R_earth / |r|)``
    (apparent radius of the Earth) and ``c`` = the angle between the directions to the
    Earth's centre (``-r``) and the Sun's centre (``s - r``).

    Args:
        sat_pos_m: geocentric satellite position(s), shape (3,) or (N, 3) [m].
        sun_pos_m: geocentric Sun position(s), same shape or broadcastable [m].
        earth_radius_m: radius of the shadowing sphere [m].
        sun_radius_m: radius of the Sun [m].

    Returns:
        ``(a_rad, b_rad, c_rad)``, each of the broadcast leading shape.
    """
    r = np.asarray(sat_pos_m, dtype=float)
    s = np.asarray(sun_pos_m, dtype=float)
    to_sun = s - r
    a = np.arcsin(np.clip(sun_radius_m / _norm(to_sun), 0.0, 1.0))
    # Inside the Earth (never on a valid orbit) the Earth fills half the sky: clip to pi/2.
    b = np.arcsin(np.clip(earth_radius_m / _norm(r), 0.0, 1.0))
    c = _angle_between(-r, to_sun)
    return a, b, c


def visible_disc_fraction(a_rad: np.ndarray | float, b_rad: np.ndarray | float, c_rad: np.ndarray | float) -> np.ndarray | float:
    """The fraction of a disc of radius ``a`` not covered by a disc of radius ``b`` at distance ``c``.

    The overlap area of two circles (Montenbruck & Gill 2000, eq. 3.87-3.88), treating the
    apparent discs as plane circles; the Earth's limb curvature that this overstates changes
    the visible fraction by less than ``a/b`` ~ 0.5 % of the penumbral value, and leaves the
    contact times (``c = a + b``, ``c = b - a``) exact.

    Returns:
        1 with the whole Sun in view, 0 in the umbra, ``1 - b^2/a^2`` in an annular eclipse
        (``b < a``), and the partial value in between; always in [0, 1].
    """
    if np.ndim(a_rad) == np.ndim(b_rad) == np.ndim(c_rad) == 0:
        return _visible_disc_fraction_scalar(float(a_rad), float(b_rad), float(c_rad))
    a, b, c = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (a_rad, b_rad, c_rad)))
    full = c >= a + b
    covered = c <= np.abs(a - b)
    partial = ~(full | covered)
    # Evaluate the overlap only where it is defined, with safe stand-ins elsewhere.
    cs = np.where(partial, c, 1.0)
    as_ = np.where(partial, a, 1.0)
    bs = np.where(partial, b, 1.0)
    x = (cs * cs + as_ * as_ - bs * bs) / (2.0 * cs)
    y = np.sqrt(np.clip(as_ * as_ - x * x, 0.0, None))
    area = as_ * as_ * np.arccos(np.clip(x / as_, -1.0, 1.0)) + bs * bs * np.arccos(np.clip((cs - x) / bs, -1.0, 1.0)) - cs * y
    partial_value = 1.0 - area / (np.pi * as_ * as_)
    inside = np.where(b >= a, 0.0, 1.0 - (b * b) / np.where(a > 0, a * a, 1.0))
    out = np.where(full, 1.0, np.where(covered, inside, partial_value))
    out = np.clip(out, 0.0, 1.0)
    return out if out.ndim else float(out)


def _visible_disc_fraction_scalar(a: float, b: float, c: float) -> float:
    """:func:`visible_disc_fraction` for one geometry, in plain floats (the root finders call it often)."""
    if c >= a + b:
        return 1.0
    if c <= abs(a - b):
        return 0.0 if b >= a else 1.0 - (b * b) / (a * a)
    x = (c * c + a * a - b * b) / (2.0 * c)
    y = math.sqrt(max(a * a - x * x, 0.0))
    area = a * a * math.acos(min(max(x / a, -1.0), 1.0)) + b * b * math.acos(min(max((c - x) / b, -1.0), 1.0)) - c * y
    return min(max(1.0 - area / (math.pi * a * a), 0.0), 1.0)


def sunlit_fraction(
    sat_pos_m: np.ndarray,
    sun_pos_m: np.ndarray,
    earth_radius_m: float = EARTH_RADIUS_M,
    sun_radius_m: float = SUN_RADIUS_M,
    earth_flattening: float = 0.0,
) -> np.ndarray | float:
    """The fraction of the solar disc visible from the satellite: a conical shadow with penumbra.

    Spherical Earth of radius ``earth_radius_m`` (no atmosphere), Sun of radius
    ``sun_radius_m``; Montenbruck & Gill, *Satellite Orbits* (2000), Sec. 3.4.2.

    Args:
        sat_pos_m: geocentric satellite position(s), equatorial axes, shape (3,) or (N, 3) [m].
        sun_pos_m: geocentric Sun position(s), broadcastable to ``sat_pos_m`` [m].
        earth_radius_m: equatorial radius of the shadowing body [m].
        sun_radius_m: radius of the Sun [m].
        earth_flattening: 0 for a sphere; WGS84's 1/298.257 for an oblate Earth, handled by
            stretching z by 1/(1 - f), which maps the spheroid onto the sphere and keeps
            straight rays straight (the Sun's disc distorts by f, 0.3 %, which is ignored).

    Returns:
        1 in full sunlight, 0 in the umbra, in between in the penumbra; shape (N,) or a float.
    """
    if earth_flattening:
        stretch = np.array([1.0, 1.0, 1.0 / (1.0 - earth_flattening)])
        sat_pos_m, sun_pos_m = np.asarray(sat_pos_m) * stretch, np.asarray(sun_pos_m) * stretch
    return visible_disc_fraction(*shadow_angles_rad(sat_pos_m, sun_pos_m, earth_radius_m, sun_radius_m))


def beta_angle_deg(r_m: np.ndarray, v_m_s: np.ndarray, sun_pos_m: np.ndarray) -> np.ndarray | float:
    """The beta angle: the Sun's elevation above the orbit plane [deg].

    ``beta = asin(h_hat . s_hat)`` with ``h = r x v`` the orbit normal, positive when the Sun
    is on the side of the orbit's angular momentum (Vallado, *Fundamentals of Astrodynamics
    and Applications*, 4th ed., Sec. 5.3).
    """
    h = np.cross(np.asarray(r_m, dtype=float), np.asarray(v_m_s, dtype=float))
    s = np.asarray(sun_pos_m, dtype=float)
    sin_beta = np.sum(h * s, axis=-1) / (_norm(h) * _norm(s))
    out = np.degrees(np.arcsin(np.clip(sin_beta, -1.0, 1.0)))
    return out if np.ndim(out) else float(out)


def raan_for_beta_deg(
    inclination_deg: float,
    beta_deg: float,
    sun_ra_deg: float,
    sun_dec_deg: float,
    ascending_node_sunlit: bool = True,
) -> float:
    """The right ascension of the ascending node that gives a circular orbit a beta angle [deg].

    From ``sin beta = sin i cos dec sin(RAAN - ra) + cos i sin dec`` (the orbit normal
    ``(sin i sin RAAN, -sin i cos RAAN, cos i)`` dotted into the Sun direction). Of the two
    solutions, ``ascending_node_sunlit`` picks the one whose ascending node lies on the day
    side (local time of the ascending node between 06:00 and 18:00).

    Raises:
        ValueError: if no node gives that beta at this inclination and season.
    """
    i = np.radians(inclination_deg)
    dec = np.radians(sun_dec_deg)
    q = (np.sin(np.radians(beta_deg)) - np.cos(i) * np.sin(dec)) / (np.sin(i) * np.cos(dec))
    if abs(q) > 1.0:
        reach = np.degrees(np.arcsin(np.clip([np.cos(i) * np.sin(dec) - np.sin(i) * np.cos(dec), np.cos(i) * np.sin(dec) + np.sin(i) * np.cos(dec)], -1, 1)))
        raise ValueError(
            f"beta_deg={beta_deg:g} is out of reach at inclination {inclination_deg:g} deg and Sun declination "
            f"{sun_dec_deg:.1f} deg: reachable {reach[0]:.1f}..{reach[1]:.1f} deg"
        )
    offset = np.degrees(np.arcsin(q))
    if not ascending_node_sunlit:
        offset = 180.0 - offset
    return float((sun_ra_deg + offset) % 360.0)


def enu_basis(latitude_deg: float, longitude_deg: float) -> np.ndarray:
    """The local east, north and up unit vectors (rows) at a geodetic point, in Earth-fixed axes.

    Up is the ellipsoid normal (Vallado, 4th ed., Sec. 3.4, SEZ/ENU frames).
    """
    lat, lon = np.radians(latitude_deg), np.radians(longitude_deg)
    return np.array(
        [
            [-np.sin(lon), np.cos(lon), 0.0],
            [-np.sin(lat) * np.cos(lon), -np.sin(lat) * np.sin(lon), np.cos(lat)],
            [np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)],
        ]
    )


def topocentric_enu_m(sat_ecef_m: np.ndarray, station_ecef_m: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """The station-to-satellite vector in the station's east/north/up axes, shape (N, 3) [m].

    Args:
        sat_ecef_m: satellite position(s) in Earth-fixed axes (ITRS), shape (N, 3) [m].
        station_ecef_m: station position, shape (3,) [m].
        basis: :func:`enu_basis` of the station.
    """
    return (np.asarray(sat_ecef_m, dtype=float) - np.asarray(station_ecef_m, dtype=float)) @ np.asarray(basis).T


def enu_elevation_deg(enu_m: np.ndarray) -> np.ndarray:
    """Geometric elevation above the horizon plane from an ENU vector (..., 3) [deg] (no refraction).

    atan2 of the vertical and horizontal parts stays accurate at the zenith, unlike asin.
    """
    enu = np.asarray(enu_m, dtype=float)
    return np.degrees(np.arctan2(enu[..., 2], np.hypot(enu[..., 0], enu[..., 1])))


def geodetic_from_fixed(xyz_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Geodetic latitude, longitude [deg] and height above the WGS84 ellipsoid [m] of Earth-fixed points.

    ``xyz_m``: ITRS (Earth-fixed) positions, shape (N, 3) [m]. The latitude is the fixed point of
    ``tan(phi) = (z + N(phi) e^2 sin(phi)) / p``, with ``p = hypot(x, y)``, the prime-vertical radius
    ``N = a / sqrt(1 - e^2 sin^2 phi)`` and ``e^2 = 2f - f^2``, iterated three times from the
    geocentric latitude (Hofmann-Wellenhof, Lichtenegger & Wasle, *GNSS*, 2008, Sec. 10.2.1; skyfield's
    ``wgs84.geographic_position_of`` does the same three steps); the height is ``hypot(p, z + N e^2 sin phi) - N``.
    Below a metre's error in height and 1e-9 deg in latitude for a LEO satellite.
    """
    xyz = np.asarray(xyz_m, dtype=float)
    x, y, z = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    a = EARTH_RADIUS_M
    f = 1.0 / WGS84_INVERSE_FLATTENING
    e2 = 2.0 * f - f * f
    p = np.hypot(x, y)
    lat = np.arctan2(z, p)
    for _ in range(3):
        e2_sin = e2 * np.sin(lat)
        n = a / np.sqrt(1.0 - e2_sin * np.sin(lat))
        hyp = z + n * e2_sin
        lat = np.arctan2(hyp, p)
    height = np.sqrt(hyp * hyp + p * p) - n
    return np.degrees(lat), np.degrees(np.arctan2(y, x)), height
