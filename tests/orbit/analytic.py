"""References the orbit tests hold the package against, not flown by any mission: an analytic
eclipse fraction, and SGP4 (through the package's own propagator) at arbitrary instants."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from mission.constants import EARTH_RADIUS_M
from mission.orbit.config import OrbitConfig, StationConfig
from mission.orbit.track import OrbitTrack, _Propagator


def sgp4_track_at(cfg: OrbitConfig, stations: Sequence[StationConfig], t_s) -> OrbitTrack:
    """The track at arbitrary increasing times ``t_s`` from the start [s]: SGP4 at those very instants."""
    return _Propagator(cfg, stations).track(np.asarray(t_s, dtype=float))


def cylindrical_eclipse_fraction(altitude_m: ArrayLike, beta_deg: ArrayLike, earth_radius_m: float = EARTH_RADIUS_M) -> np.ndarray | float:
    """The fraction of a circular orbit spent in a cylindrical Earth shadow.

    ``f = (1/pi) acos( sqrt(h^2 + 2 R h) / ((R + h) cos beta) )`` for ``|beta| < beta*`` =
    ``asin(R / (R + h))``, and 0 beyond: Rickman, *Introduction to Orbital Mechanics and
    Spacecraft Attitudes for Thermal Engineers* (NASA Engineering and Safety Center, TFAWS
    short course), "eclipse fraction"; the same cylinder geometry as Wertz & Larson, *Space
    Mission Analysis and Design* (3rd ed.), ch. 5.

    Args:
        altitude_m: orbit altitude above the shadowing sphere [m].
        beta_deg: beta angle [deg].
        earth_radius_m: radius of the shadow cylinder [m].
    """
    h = np.asarray(altitude_m, dtype=float)
    r = earth_radius_m
    cos_beta = np.cos(np.radians(np.asarray(beta_deg, dtype=float)))
    ratio = np.sqrt(h * h + 2.0 * r * h) / ((r + h) * np.where(cos_beta > 0, cos_beta, np.inf))
    out = np.where(ratio < 1.0, np.arccos(np.clip(ratio, -1.0, 1.0)) / np.pi, 0.0)
    return out if out.ndim else float(out)
