"""Earth's albedo and infrared loads on a nadir-facing surface, from the orbit geometry.

A flat surface facing nadir at radius ``r = H R`` from a spherical Earth of radius ``R``
sees the whole visible cap (central angle ``lambda < lambda_0 = arccos(1/H)``). Its view
factor to Earth is the classic plate-to-sphere result (Gilmore, *Spacecraft Thermal Control
Handbook* vol. 1, 2nd ed., 2002, ch. 2, planetary view factors; Howell's *Catalog of
Radiation Heat Transfer Configuration Factors*, differential plane element whose normal
passes through the sphere's centre):

    F = 1 / H^2 = (R / (R + h))^2.

Earth IR (a diffuse, uniform emitter) then gives ``q_IR = E_IR F``. Albedo is sunlight
reflected diffusely (Lambert) with radiance ``L = a S cos(zeta) / pi`` where the ground point
is sunlit (solar zenith ``zeta < 90 deg``), so the irradiance on the plate is the integral over
the visible *sunlit* part of the cap

    q_alb = a S K,    K = (1/pi) \\int_cap max(0, cos zeta) cos(beta_e) cos(beta_p) / d^2 dA,

with ``beta_e`` the emission angle at the ground, ``beta_p`` the incidence angle at the plate
and ``d`` the distance between them. ``K`` is the *albedo view factor*; by symmetry it depends
only on the altitude and on the solar zenith angle at the sub-satellite point, so it is
tabulated once per altitude band and interpolated. Without the ``cos zeta`` factor the same
integral is ``F`` (the quadrature is checked against it). The cheap approximation
``K ~ F max(0, cos zeta_ss)`` (Gilmore ch. 2) is :func:`albedo_view_factor_cosine`.

Pure numpy; positions are geocentric vectors in metres with xyz on the last axis.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..constants import EARTH_MEAN_RADIUS_M

__all__ = [
    "EARTH_MEAN_RADIUS_M",
    "nadir_view_factor",
    "albedo_view_factor_cap",
    "albedo_view_factor",
    "albedo_view_factor_cosine",
    "subsatellite_zenith_rad",
]


# Cap quadrature: Gauss-Legendre in the central angle; the azimuth is integrated in closed
# form (albedo_view_factor_cap), so the terminator's kink costs nothing. 96 rings agree with
# 384 to < 1e-6 at every zenith angle (design/earth_loads.md; tested).
_N_RING = 96
# Table resolution (see albedo_view_factor for the interpolation error).
_ZENITH_STEP_DEG = 0.25
_ALTITUDE_STEP_M = 10_000.0
_N_ZENITH = round(180.0 / _ZENITH_STEP_DEG) + 1


def nadir_view_factor(altitude_m, earth_radius_m: float = EARTH_MEAN_RADIUS_M):
    """View factor from a nadir-facing plate to a spherical Earth, ``(R / (R + h))^2``.

    Gilmore (2002) ch. 2; Howell's catalog (plane element facing the sphere). 0.860 at
    500 km, 0.880 at 420 km, 0.812 at 700 km.

    Args:
        altitude_m: height of the plate above the sphere [m], scalar or array (> 0).
        earth_radius_m: the sphere's radius [m].
    """
    h = np.asarray(altitude_m, dtype=float)
    out = (earth_radius_m / (earth_radius_m + h)) ** 2
    return float(out) if out.ndim == 0 else out


def subsatellite_zenith_rad(position_m, sun_position_m):
    """Solar zenith angle at the sub-satellite point [rad] (angle between r and the Sun).

    Args:
        position_m: geocentric satellite position(s), shape (3,) or (N, 3) [m].
        sun_position_m: geocentric Sun position(s), same shape [m].
    """
    r = np.asarray(position_m, dtype=float)
    s = np.asarray(sun_position_m, dtype=float)
    cos_z = np.sum(r * s, axis=-1) / (np.linalg.norm(r, axis=-1) * np.linalg.norm(s, axis=-1))
    return np.arccos(np.clip(cos_z, -1.0, 1.0))


def albedo_view_factor_cap(zenith_rad, altitude_m, earth_radius_m: float = EARTH_MEAN_RADIUS_M, n_ring: int = _N_RING, sunlit_only: bool = True) -> np.ndarray:
    """The albedo view factor ``K`` by quadrature over the visible cap (module doc).

    The satellite is on the z axis at ``r = R + h``; the Sun is in the x-z plane at
    ``zenith_rad`` from z. A ground point at central angle ``lam`` and azimuth ``phi`` has
    ``cos zeta = a cos phi + b`` with ``a = sin lam sin z``, ``b = cos lam cos z``,
    ``d^2 = r^2 + R^2 - 2 r R cos lam``, ``cos beta_e = (r cos lam - R)/d``,
    ``cos beta_p = (r - R cos lam)/d``, ``dA = R^2 sin lam``. Only ``cos zeta`` depends on
    ``phi``, and its sunlit part integrates in closed form over a ring::

        int_0^2pi max(0, a cos phi + b) dphi = 2 pi b                    (b >= a: all sunlit)
                                             = 0                         (b <= -a: all dark)
                                             = 2 (b phi0 + a sin phi0)   (else; cos phi0 = -b / a)

    so the azimuth is exact (the terminator's kink is where the cut falls) and only the ring
    angle is a quadrature (Gauss-Legendre, ``n_ring`` nodes).

    Args:
        zenith_rad: solar zenith angle(s) at the sub-satellite point [rad], any shape.
        altitude_m: plate altitude [m], scalar.
        earth_radius_m: sphere radius [m].
        n_ring: quadrature nodes in central angle.
        sunlit_only: ``False`` drops the ``max(0, cos zeta)`` factor, which gives ``F`` (a check).

    Returns:
        ``K`` (dimensionless), the shape of ``zenith_rad``.
    """
    R = float(earth_radius_m)
    r = R + float(altitude_m)
    lam0 = math.acos(R / r)
    x, w = np.polynomial.legendre.leggauss(n_ring)
    lam = 0.5 * lam0 * (x + 1.0)
    w_lam = 0.5 * lam0 * w
    cl, sl = np.cos(lam), np.sin(lam)
    d2 = r * r + R * R - 2.0 * r * R * cl
    # Geometric kernel per ring: cos(beta_e) cos(beta_p) / d^2 * dA / pi (the d's give d^4).
    kern = (r * cl - R) * (r - R * cl) / (d2 * d2) * R * R * sl * w_lam / math.pi
    z = np.asarray(zenith_rad, dtype=float)
    if not sunlit_only:
        return np.full(z.shape, 2.0 * math.pi * kern.sum())
    zf = z.reshape(-1, 1)
    a = sl[None, :] * np.abs(np.sin(zf))  # >= 0; the integral is even in a
    b = cl[None, :] * np.cos(zf)
    with np.errstate(divide="ignore", invalid="ignore"):
        phi0 = np.arccos(np.clip(-b / a, -1.0, 1.0))
    ring = np.where(
        b >= a, 2.0 * math.pi * b, np.where(b <= -a, 0.0, 2.0 * (b * phi0 + a * np.sqrt(np.maximum(1.0 - (b / np.where(a > 0, a, 1.0)) ** 2, 0.0))))
    )
    return (ring @ kern).reshape(z.shape)


def albedo_view_factor(position_m, sun_position_m, earth_radius_m: float = EARTH_MEAN_RADIUS_M) -> np.ndarray:
    """``K`` along a track: the cap integral tabulated in (altitude, zenith) and interpolated.

    The table has fixed nodes (every 10 km, every 0.25 deg), each altitude row computed once
    per process, so a year of track costs as much as a day. Bilinear interpolation errs by
    < 2e-5 in ``K`` (1.5e-5 from the zenith step, 1.3e-6 from the altitude step at 500 km).

    Args:
        position_m: geocentric satellite positions, shape (N, 3) [m].
        sun_position_m: geocentric Sun positions, shape (N, 3) [m].
        earth_radius_m: sphere radius [m].

    Returns:
        ``K`` per sample, shape (N,).
    """
    pos = np.atleast_2d(np.asarray(position_m, dtype=float))
    zen = np.atleast_1d(subsatellite_zenith_rad(pos, np.atleast_2d(sun_position_m)))
    alt = np.linalg.norm(pos, axis=-1) - earth_radius_m
    fa = alt / _ALTITUDE_STEP_M
    ia = np.floor(fa).astype(int)
    ta = fa - ia
    fz = zen / math.radians(_ZENITH_STEP_DEG)
    iz = np.clip(fz.astype(int), 0, _N_ZENITH - 2)
    tz = fz - iz
    out = np.empty(len(alt))
    for node in np.unique(ia):
        sel = ia == node
        lo, hi = _table_row(int(node), earth_radius_m), _table_row(int(node) + 1, earth_radius_m)
        i, t = iz[sel], tz[sel]
        k0 = lo[i] * (1 - t) + lo[i + 1] * t
        k1 = hi[i] * (1 - t) + hi[i + 1] * t
        out[sel] = k0 * (1 - ta[sel]) + k1 * ta[sel]
    return out


@functools.lru_cache(maxsize=64)
def _table_row(altitude_node: int, earth_radius_m: float) -> np.ndarray:
    """``K`` on the zenith grid at altitude ``altitude_node * 10 km`` (read-only)."""
    z_grid = np.radians(np.linspace(0.0, 180.0, _N_ZENITH))
    row = albedo_view_factor_cap(z_grid, max(altitude_node * _ALTITUDE_STEP_M, 1.0), earth_radius_m)
    row.setflags(write=False)
    return row


def albedo_view_factor_cosine(position_m, sun_position_m, earth_radius_m: float = EARTH_MEAN_RADIUS_M) -> np.ndarray:
    """The cheap approximation ``K ~ F max(0, cos zeta_ss)`` (Gilmore 2002, ch. 2).

    It is exact at the sub-solar point only in the limit ``h -> 0`` and drops the sunlit
    crescent that a satellite near or past the terminator still sees (``design/earth_loads.md``).
    """
    pos = np.atleast_2d(np.asarray(position_m, dtype=float))
    zen = subsatellite_zenith_rad(pos, np.atleast_2d(sun_position_m))
    alt = np.linalg.norm(pos, axis=-1) - earth_radius_m
    return nadir_view_factor(alt, earth_radius_m) * np.maximum(np.cos(zen), 0.0)
