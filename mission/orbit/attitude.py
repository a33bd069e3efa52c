"""Attitude and pointing: the body frame along a track, the Sun and the Earth as the body sees them.

Pure numpy. Everything here takes a track's GCRS vectors (satellite position and velocity,
the geocentric Sun) and returns per-sample arrays that the power and thermal models read:
the Sun's direction in the body frame, the cosine of incidence on a solar array, the Sun's
distance factor ``(1 AU / r)^2``, each face's projected area towards the Sun and each
face's view factor to the Earth.

Body frame. ``nadir`` (the default): +z towards the Earth's centre, +y along the negative
orbit normal ``-h`` (``h = r x v``), +x = y x z, along the velocity for a circular orbit:
the local-vertical/local-horizontal frame of Wertz & Larson, *Space Mission Analysis and
Design*, 3rd ed., 1999, Sec. 11.1 (roll, pitch, yaw about x, y, z). ``sun``: -z (the zenith
face) at the Sun, +x as close to nadir as the Sun allows, y = z x x.

Array pointing (``power.array.pointing``):

- ``two_axis``: the array tracks the Sun, cos = 1.
- ``one_axis``: a drive about the body's y axis (the orbit normal when nadir-pointing): the
  array normal follows the Sun's projection onto the x-z plane, cos = sqrt(1 - s_y^2)
  (= cos beta nadir-pointing; SMAD Sec. 11.4).
- ``fixed``: a body-fixed normal n, cos = max(0, s . n).

Beta sign: the Sun is on the ``+h`` side for beta > 0 (Vallado, 4th ed., Sec. 5.3), i.e. on
the body's -y side when nadir-pointing, so a body-fixed array facing the Sun on a dawn-dusk
orbit with beta < 0 has ``normal_body = (0, 1, 0)``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "ASTRONOMICAL_UNIT_M",
    "ATTITUDES",
    "POINTINGS",
    "FACE_NORMALS",
    "body_axes",
    "sun_in_body",
    "nadir_in_body",
    "sun_distance_factor",
    "array_cosine",
    "projected_areas_m2",
    "plate_view_factor_to_sphere",
    "face_earth_view_factors",
    "face_areas_towards_m2",
]

#: The astronomical unit [m] (IAU 2012 Resolution B2, exact).
ASTRONOMICAL_UNIT_M = 149_597_870_700.0

ATTITUDES = ("nadir", "sun")
POINTINGS = ("fixed", "one_axis", "two_axis")

#: Outward normals of a box's six faces in the body frame, in the order
#: +x, -x, +y, -y, +z (nadir when nadir-pointing), -z (zenith).
FACE_NORMALS = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def body_axes(position_m, velocity_m_s, sun_position_m, attitude: str = "nadir") -> np.ndarray:
    """The body axes in GCRS at each sample, shape (N, 3, 3): rows are x, y, z.

    Args:
        position_m, velocity_m_s: the satellite's GCRS position and velocity, (N, 3).
        sun_position_m: the geocentric Sun, (N, 3) [m].
        attitude: ``nadir`` or ``sun`` (see the module docstring).
    """
    r = np.atleast_2d(np.asarray(position_m, dtype=float))
    v = np.atleast_2d(np.asarray(velocity_m_s, dtype=float))
    nadir = _unit(-r)
    if attitude == "nadir":
        y = _unit(-np.cross(r, v))
        z = nadir
        x = np.cross(y, z)
    elif attitude == "sun":
        s = _unit(np.atleast_2d(np.asarray(sun_position_m, dtype=float)) - r)
        z = -s
        x = nadir - np.sum(nadir * z, axis=-1, keepdims=True) * z
        norm = np.linalg.norm(x, axis=-1, keepdims=True)
        # Sun exactly at nadir or zenith: +x along the velocity instead (any choice is valid there).
        vel = _unit(v - np.sum(v * z, axis=-1, keepdims=True) * z)
        x = np.where(norm > 1e-9, x / np.where(norm > 1e-9, norm, 1.0), vel)
        y = np.cross(z, x)
    else:
        raise ValueError(f"attitude must be one of {ATTITUDES}, got {attitude!r}")
    return np.stack([x, y, z], axis=-2)


def sun_in_body(axes: np.ndarray, position_m, sun_position_m) -> np.ndarray:
    """Unit vector from the satellite to the Sun in the body frame, (N, 3)."""
    s = _unit(np.atleast_2d(np.asarray(sun_position_m, dtype=float)) - np.atleast_2d(position_m))
    return np.einsum("nij,nj->ni", axes, s)


def nadir_in_body(axes: np.ndarray, position_m) -> np.ndarray:
    """Unit vector to the Earth's centre in the body frame, (N, 3)."""
    return np.einsum("nij,nj->ni", axes, _unit(-np.atleast_2d(np.asarray(position_m, dtype=float))))


def sun_distance_factor(position_m, sun_position_m) -> np.ndarray:
    """``(1 AU / |sun - r|)^2``: the solar irradiance relative to its 1-AU value.

    The Earth's orbital eccentricity (0.0167) makes it 1.034 in early January and 0.967 in
    early July (inverse-square law; the solar constant is defined at 1 AU, Kopp & Lean 2011).
    """
    d = np.linalg.norm(np.atleast_2d(np.asarray(sun_position_m, dtype=float)) - np.atleast_2d(np.asarray(position_m, dtype=float)), axis=-1)
    return (ASTRONOMICAL_UNIT_M / d) ** 2


def array_cosine(sun_body: np.ndarray, pointing: str, normal_body=(0.0, 0.0, -1.0)) -> np.ndarray:
    """Cosine of the Sun's incidence on the array at each sample (0 when the Sun is behind it).

    Args:
        sun_body: the Sun's unit vector in the body frame, (N, 3).
        pointing: ``fixed``, ``one_axis`` or ``two_axis``.
        normal_body: the array's normal in the body frame (``fixed`` only; normalised here).
    """
    s = np.atleast_2d(np.asarray(sun_body, dtype=float))
    if pointing == "two_axis":
        return np.ones(len(s))
    if pointing == "one_axis":
        return np.sqrt(np.clip(1.0 - s[:, 1] ** 2, 0.0, 1.0))
    if pointing == "fixed":
        n = np.asarray(normal_body, dtype=float)
        norm = math.sqrt(float(n @ n))
        if not norm > 0:
            raise ValueError(f"normal_body must be a non-zero vector, got {tuple(normal_body)!r}")
        return np.clip(s @ (n / norm), 0.0, 1.0)
    raise ValueError(f"pointing must be one of {POINTINGS}, got {pointing!r}")


def projected_areas_m2(direction_body: np.ndarray, face_areas_m2) -> np.ndarray:
    """Area of the faces lit from ``direction_body``, projected onto the plane normal to it [m^2].

    Sum over faces of ``A_i max(0, n_i . d)`` (a flat face is lit on its outer side only;
    the box is convex, so no face shades another). Shape (N,).

    Args:
        direction_body: unit vectors in the body frame, (N, 3).
        face_areas_m2: the six faces' areas, in :data:`FACE_NORMALS` order.
    """
    d = np.atleast_2d(np.asarray(direction_body, dtype=float))
    return np.clip(d @ FACE_NORMALS.T, 0.0, None) @ np.asarray(face_areas_m2, dtype=float)


def plate_view_factor_to_sphere(radius_ratio, tilt_rad) -> np.ndarray | float:
    """View factor from a plate element to a sphere, its normal ``tilt_rad`` from the sphere's centre.

    ``H = r / R`` (distance from the centre over the radius). Whole sphere in view
    (tilt <= pi/2 - asin(1/H)): ``F = cos(tilt) / H^2``; out of view (tilt >= pi/2 +
    asin(1/H)): 0; between, the partial-view form (Howell, *A Catalog of Radiation Heat
    Transfer Configuration Factors*, "differential planar element to a sphere, element
    tilted so that its plane cuts the sphere"; Gilmore, *Spacecraft Thermal Control Handbook* vol. 1, 2002, ch. 2, eq. for
    ``F`` of an inclined plate):

        F = 1/2 - (1/pi) asin(sqrt(H^2 - 1) / (H sin t))
            + (1/(pi H^2)) [cos t acos(-sqrt(H^2 - 1) cot t) - sqrt(H^2 - 1) sqrt(1 - H^2 cos^2 t)].

    Checked against a direct quadrature over the visible cap in ``tests/orbit/test_attitude.py``.
    """
    h = np.asarray(radius_ratio, dtype=float)
    t = np.asarray(tilt_rad, dtype=float)
    h, t = np.broadcast_arrays(h, t)
    half = np.arcsin(1.0 / h)
    full = t <= 0.5 * np.pi - half
    none = t >= 0.5 * np.pi + half
    out = np.where(full, np.cos(t) / h**2, 0.0)
    part = ~(full | none)
    if np.any(part):
        hp, tp = h[part], t[part]
        root = np.sqrt(hp**2 - 1.0)
        sin_t, cos_t = np.sin(tp), np.cos(tp)
        x = np.clip(root / (hp * sin_t), -1.0, 1.0)
        y = np.clip(-root * cos_t / sin_t, -1.0, 1.0)
        val = 0.5 - np.arcsin(x) / np.pi + (cos_t * np.arccos(y) - root * np.sqrt(np.clip(1.0 - hp**2 * cos_t**2, 0.0, None))) / (np.pi * hp**2)
        out = out.copy()
        out[part] = np.clip(val, 0.0, None)
    return out if out.ndim else float(out)


def face_earth_view_factors(nadir_body: np.ndarray, radius_m, earth_radius_m: float) -> np.ndarray:
    """Each face's view factor to the Earth at each sample, (N, 6) (:data:`FACE_NORMALS` order)."""
    n = np.atleast_2d(np.asarray(nadir_body, dtype=float))
    cos_tilt = np.clip(n @ FACE_NORMALS.T, -1.0, 1.0)
    ratio = np.asarray(radius_m, dtype=float)[:, None] / earth_radius_m
    return np.asarray(plate_view_factor_to_sphere(np.broadcast_to(ratio, cos_tilt.shape), np.arccos(cos_tilt)))


def face_areas_towards_m2(face_areas_m2, sun_body, nadir_body, radius_m, earth_radius_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The faces' area towards the Sun, and ``sum_i A_i F_i`` towards the Earth, at each sample [m^2].

    Args:
        face_areas_m2: the six faces' (bare) areas, :data:`FACE_NORMALS` order.
        sun_body, nadir_body: the Sun's and the Earth's centre's unit vectors in the body frame, (N, 3).
        radius_m: the satellite's distance from the Earth's centre, (N,) [m].
        earth_radius_m: the Earth's radius of the view factors [m].
    """
    faces = np.asarray(face_areas_m2, dtype=float)
    return (projected_areas_m2(sun_body, faces), face_earth_view_factors(nadir_body, radius_m, earth_radius_m) @ faces)
