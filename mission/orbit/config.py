"""Orbit and ground-station scenario sections (frozen dataclasses only; the maths is in :mod:`.elements`).

The orbit is given either as a two-line element set (TLE) or as mean elements; both are
propagated with SGP4 (:mod:`mission.orbit.track`). Ground stations are geodetic points on
the WGS84 ellipsoid with a minimum elevation for a usable link.
"""

from __future__ import annotations

import dataclasses
from datetime import datetime, timedelta, timezone
from typing import Literal

from ..constants import EARTH_RADIUS_M, SECONDS_PER_DAY
from ..errors import ScenarioError
from ..schema import spec
from .elements import (
    MIN_PERIGEE_ALTITUDE_KM,
    check_tle,
    kepler_period_s,
    parse_utc,
    semi_major_axis_m,
    tle_mean_motion_rev_per_day,
)

__all__ = [
    "orbit_start_utc",
    "orbit_period_estimate_s",
    "MICIUS_TLE_LINE1",
    "MICIUS_TLE_LINE2",
    "MICIUS_START_UTC",
    "MICIUS_STATIONS",
    "StationConfig",
    "OrbitConfig",
]

#: Micius (NORAD 41731) TLE, epoch 2017-05-21 20:56 UTC, from the OpenSATQKD Micius pass
#: presets (``micius_data/micius22may17.json``); see ``shared/reference/micius.md``.
MICIUS_TLE_LINE1 = "1 41731U 16051A   17141.87236700 +.00000610 +00000-0 +27955-4 0  9995"
MICIUS_TLE_LINE2 = "2 41731 097.3684 058.8057 0014110 010.8463 074.5413 15.24146399042517"
#: The start of the Micius reference run (the night of the OpenSATQKD preset).
MICIUS_START_UTC = "2017-05-22T00:00:00Z"


@dataclasses.dataclass(frozen=True)
class StationConfig:
    """A ground station: a geodetic point on the WGS84 ellipsoid and its usable elevation."""

    name: str = spec(doc="station name, used in event records")
    latitude_deg: float = spec(doc="geodetic latitude, north positive [deg]", ge=-90.0, le=90.0)
    longitude_deg: float = spec(doc="longitude, east positive [deg]", ge=-180.0, le=360.0)
    altitude_m: float = spec(0.0, doc="height above the WGS84 ellipsoid [m]", ge=-500.0, le=9000.0)
    min_elevation_deg: float = spec(10.0, doc="lowest elevation at which the link is usable [deg]", ge=0.0, le=90.0)

    def validate(self, path: str) -> None:
        """Reject an empty name (the bounds are checked by the parser)."""
        if not self.name.strip():
            raise ScenarioError(f"{path}.name" if path else "name", self.name, "give the station a non-empty name")


#: The Micius quantum ground stations (``shared/reference/micius.md``): Nanshan (Ürümqi) and
#: Xinglong from the OpenSATQKD presets, Delingha from Yin et al., Nature 582, 501 (2020).
#: Quantum links ran above ~10-15 deg (Yin et al., Science 356, 1140 (2017)).
MICIUS_STATIONS: tuple[StationConfig, ...] = (
    StationConfig(name="Nanshan", latitude_deg=43.4755, longitude_deg=87.1767, altitude_m=2080.0),
    StationConfig(name="Delingha", latitude_deg=37.378, longitude_deg=97.727, altitude_m=3153.0),
    StationConfig(name="Xinglong", latitude_deg=40.396, longitude_deg=117.577, altitude_m=893.0),
)

_ELEMENT_FIELDS = ("inclination_deg", "eccentricity", "raan_deg", "arg_perigee_deg", "mean_anomaly_deg", "epoch_utc")


@dataclasses.dataclass(frozen=True)
class OrbitConfig:
    """The satellite's orbit: a TLE, or SGP4 mean elements, and when the simulation starts.

    Give either ``tle_line1`` and ``tle_line2``, or ``altitude_km`` and ``inclination_deg``
    (with optional eccentricity, angles and epoch). With neither, the orbit is Micius's
    published TLE and the run starts at 2017-05-22T00:00:00Z. ``start_utc`` defaults to the
    element epoch.
    """

    tle_line1: str | None = spec(None, doc="TLE line 1 (69 columns, checksum verified)")
    tle_line2: str | None = spec(None, doc="TLE line 2 (69 columns, checksum verified)")
    altitude_km: float | None = spec(None, doc="mean altitude a - R_earth of the mean elements [km]", gt=0.0, le=40_000.0)
    inclination_deg: float | None = spec(None, doc="inclination [deg]", ge=0.0, le=180.0)
    eccentricity: float | None = spec(None, doc="eccentricity (default 0)", ge=0.0, lt=1.0)
    raan_deg: float | None = spec(None, doc="right ascension of the ascending node [deg] (default 0)", ge=-360.0, le=360.0)
    arg_perigee_deg: float | None = spec(None, doc="argument of perigee [deg] (default 0)", ge=-360.0, le=360.0)
    mean_anomaly_deg: float | None = spec(None, doc="mean anomaly at epoch [deg] (default 0)", ge=-360.0, le=360.0)
    epoch_utc: str | None = spec(None, doc="epoch of the mean elements, ISO 8601 UTC (default: start_utc)")
    start_utc: str | None = spec(None, doc="when the simulation starts, ISO 8601 UTC (default: the element epoch)")
    attitude: Literal["nadir", "sun"] = spec(
        "nadir", doc="body frame: nadir (+z down, +y along -orbit normal) or sun (-z face at the Sun); see mission/orbit/attitude.py"
    )

    def __post_init__(self) -> None:
        # The Micius default applies only when the author gave no orbit at all, so that
        # giving mean elements never collides with a default TLE.
        if (
            self.tle_line1 is None
            and self.tle_line2 is None
            and self.altitude_km is None
            and not any(getattr(self, name) is not None for name in _ELEMENT_FIELDS)
        ):
            object.__setattr__(self, "tle_line1", MICIUS_TLE_LINE1)
            object.__setattr__(self, "tle_line2", MICIUS_TLE_LINE2)
            if self.start_utc is None:
                object.__setattr__(self, "start_utc", MICIUS_START_UTC)

    @property
    def uses_tle(self) -> bool:
        """True when the orbit comes from a TLE, False for mean elements."""
        return self.tle_line1 is not None or self.tle_line2 is not None

    def validate(self, path: str = "orbit") -> None:
        """Check that exactly one orbit description is given and that it is physical.

        Raises:
            ScenarioError: naming the field, its value and the fix.
        """
        where = path or "orbit"
        if self.uses_tle:
            self._validate_tle(where)
        else:
            self._validate_elements(where)
        if self.start_utc is not None:
            parse_utc(self.start_utc, f"{where}.start_utc")

    def _validate_tle(self, where: str) -> None:
        for name in ("altitude_km",) + _ELEMENT_FIELDS:
            if getattr(self, name) is not None:
                raise ScenarioError(
                    f"{where}.{name}",
                    getattr(self, name),
                    "give either a TLE (tle_line1, tle_line2) or mean elements (altitude_km, inclination_deg, ...), "
                    "not both: remove this field or the TLE lines",
                )
        for name in ("tle_line1", "tle_line2"):
            if getattr(self, name) is None:
                raise ScenarioError(f"{where}.{name}", ..., "a TLE needs both tle_line1 and tle_line2")
        assert self.tle_line1 is not None and self.tle_line2 is not None  # both checked just above
        check_tle(self.tle_line1, self.tle_line2, where)

    def _validate_elements(self, where: str) -> None:
        if self.altitude_km is None:
            first = next(name for name in _ELEMENT_FIELDS if getattr(self, name) is not None)
            raise ScenarioError(
                f"{where}.altitude_km",
                ...,
                f"mean elements ({first} was given) need altitude_km, or give a TLE instead",
            )
        if self.inclination_deg is None:
            raise ScenarioError(f"{where}.inclination_deg", ..., "mean elements need inclination_deg [deg], 0..180")
        if self.altitude_km < MIN_PERIGEE_ALTITUDE_KM:
            raise ScenarioError(
                f"{where}.altitude_km",
                self.altitude_km,
                f"must be >= {MIN_PERIGEE_ALTITUDE_KM:g} km: lower orbits would decay within days",
            )
        semi_major_km = EARTH_RADIUS_M / 1e3 + self.altitude_km
        perigee_km = semi_major_km * (1.0 - (self.eccentricity or 0.0)) - EARTH_RADIUS_M / 1e3
        if perigee_km < MIN_PERIGEE_ALTITUDE_KM:
            e_max = 1.0 - (EARTH_RADIUS_M / 1e3 + MIN_PERIGEE_ALTITUDE_KM) / semi_major_km
            inside = "inside the Earth" if perigee_km < 0 else "so low the orbit would decay within days"
            raise ScenarioError(
                f"{where}.eccentricity",
                self.eccentricity,
                f"puts perigee at {perigee_km:.0f} km altitude ({inside}); with altitude_km={self.altitude_km:g} "
                f"the eccentricity must be <= {e_max:.4f} to keep perigee above {MIN_PERIGEE_ALTITUDE_KM:g} km",
            )
        if self.epoch_utc is None and self.start_utc is None:
            raise ScenarioError(f"{where}.epoch_utc", ..., "mean elements need epoch_utc or start_utc (ISO 8601 UTC)")
        if self.epoch_utc is not None:
            parse_utc(self.epoch_utc, f"{where}.epoch_utc")


def orbit_start_utc(cfg: OrbitConfig) -> datetime:
    """``t = 0`` of a run: ``start_utc``, else the element epoch (mean elements) or the TLE epoch."""
    if cfg.start_utc is not None:
        return parse_utc(cfg.start_utc, "orbit.start_utc")
    if not cfg.uses_tle:
        return parse_utc(cfg.epoch_utc or "", "orbit.epoch_utc")
    from sgp4.api import Satrec

    sat = Satrec.twoline2rv(cfg.tle_line1, cfg.tle_line2)
    return datetime(2000, 1, 1, 12, tzinfo=timezone.utc) + timedelta(days=sat.jdsatepoch + sat.jdsatepochF - 2451545.0)


def orbit_period_estimate_s(cfg: OrbitConfig) -> float:
    """The orbital period [s]: from the TLE's mean motion, or Kepler's law for mean elements."""
    if cfg.uses_tle:
        return SECONDS_PER_DAY / tle_mean_motion_rev_per_day(cfg.tle_line1 or "", cfg.tle_line2 or "")
    return kepler_period_s(semi_major_axis_m(cfg.altitude_km or 0.0))
