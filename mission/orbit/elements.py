"""Orbital elements: TLE checks, UTC parsing and Kepler's third law (pure; sgp4 imported lazily)."""

from __future__ import annotations

import math
from datetime import datetime, timezone

from ..constants import EARTH_MU_M3_S2, EARTH_RADIUS_M
from ..errors import ScenarioError

__all__ = [
    "MIN_PERIGEE_ALTITUDE_KM",
    "MIN_MEAN_MOTION_REV_PER_DAY",
    "MAX_MEAN_MOTION_REV_PER_DAY",
    "EPHEMERIS_RANGE_UTC",
    "parse_utc",
    "check_tle",
    "tle_mean_motion_rev_per_day",
    "semi_major_axis_m",
    "kepler_period_s",
]

#: Mean motions of Earth orbits this simulator flies: GEO (1.0027 rev/day) to 150 km (~16.5 rev/day).
MIN_MEAN_MOTION_REV_PER_DAY = 0.9
MAX_MEAN_MOTION_REV_PER_DAY = 17.0
#: The span of the shipped Sun ephemeris, JPL DE421 (skyfield-data): 1899-07-29 to 2053-10-09. A
#: mission must start and end inside it (a day's margin each side).
EPHEMERIS_RANGE_UTC = (datetime(1899, 7, 30, tzinfo=timezone.utc), datetime(2053, 10, 8, tzinfo=timezone.utc))

#: Below this perigee altitude an uncontrolled satellite re-enters within days
#: (drag lifetime at 150 km is ~1 day; e.g. Wertz & Larson, SMAD 3rd ed., Fig. 8-4).
MIN_PERIGEE_ALTITUDE_KM = 150.0


def parse_utc(text: str, path: str) -> datetime:
    """An ISO 8601 UTC instant as an aware :class:`datetime` (a naive one is taken as UTC).

    Args:
        text: e.g. ``2017-05-22T00:00:00Z`` or ``2017-05-22 00:00:00+00:00``.
        path: the dotted YAML path of the field, for the error message.

    Raises:
        ScenarioError: if the text is not an ISO 8601 date-time.
    """
    try:
        # Python < 3.11 rejects a trailing "Z"; spell it as an offset so every version agrees.
        stamp = datetime.fromisoformat(text.strip().replace("Z", "+00:00").replace("z", "+00:00"))
    except (ValueError, AttributeError):
        raise ScenarioError(path, text, "expected an ISO 8601 UTC date-time such as 2017-05-22T00:00:00Z") from None
    if stamp.tzinfo is None:
        stamp = stamp.replace(tzinfo=timezone.utc)
    return stamp.astimezone(timezone.utc)


def check_tle(line1: str, line2: str, where: str = "orbit") -> None:
    """Verify a TLE's checksums and column format with sgp4, and that SGP4 can propagate it.

    Raises:
        ScenarioError: naming ``<where>.tle_line1`` or ``.tle_line2`` with sgp4's own message.
    """
    from sgp4.api import SGP4_ERRORS, Satrec
    from sgp4.earth_gravity import wgs72
    from sgp4.io import twoline2rv, verify_checksum

    for name, line in (("tle_line1", line1), ("tle_line2", line2)):
        if len(line.rstrip()) != 69:
            raise ScenarioError(f"{where}.{name}", line, f"a TLE line has 69 columns, this one {len(line.rstrip())}: copy the whole line")
        try:
            verify_checksum(line)
        except ValueError as exc:
            raise ScenarioError(f"{where}.{name}", line, f"sgp4 rejects it: {_one_line(exc)}; fix the line") from None
    try:
        twoline2rv(line1, line2, wgs72)
    except (ArithmeticError, IndexError) as exc:  # e.g. a mean motion of 0: sgp4 divides by it
        raise ScenarioError(
            f"{where}.tle_line2", line2, f"sgp4 cannot read its elements ({type(exc).__name__}); check the mean motion and the other fields"
        ) from None
    except ValueError as exc:
        text = str(exc)
        name = "tle_line2" if "line 2" in text or "do not match" in text else "tle_line1"
        line = line2 if name == "tle_line2" else line1
        raise ScenarioError(f"{where}.{name}", line, f"sgp4 rejects it: {_one_line(exc)}") from None
    satrec = Satrec.twoline2rv(line1, line2)
    revs = tle_mean_motion_rev_per_day(line1, line2)
    if not MIN_MEAN_MOTION_REV_PER_DAY <= revs <= MAX_MEAN_MOTION_REV_PER_DAY:
        raise ScenarioError(
            f"{where}.tle_line2",
            line2,
            f"mean motion {revs:g} rev/day: an Earth orbit from LEO to GEO has {MIN_MEAN_MOTION_REV_PER_DAY:g} to {MAX_MEAN_MOTION_REV_PER_DAY:g}",
        )
    error, _, _ = satrec.sgp4_tsince(0.0)
    if error:
        raise ScenarioError(f"{where}.tle_line2", line2, f"SGP4 cannot propagate it: {SGP4_ERRORS[error]}")


def tle_mean_motion_rev_per_day(line1: str, line2: str) -> float:
    """The TLE's (Kozai) mean motion [rev/day], as SGP4 reads it."""
    from sgp4.api import Satrec

    return float(Satrec.twoline2rv(line1, line2).no_kozai) * 1440.0 / (2.0 * math.pi)


def _one_line(exc: Exception) -> str:
    """sgp4's multi-line format message shortened to its first line and the column template."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    template = [ln for ln in lines if "NNNN" in ln]
    head = lines[0] if lines else type(exc).__name__
    return f"{head} (expected columns: {template[0]})" if template else head


def semi_major_axis_m(altitude_km: float) -> float:
    """The semi-major axis [m] of mean elements with mean altitude ``altitude_km`` above R_earth."""
    return EARTH_RADIUS_M + 1e3 * altitude_km


def kepler_period_s(semi_major_m: float) -> float:
    """Kepler's third law, T = 2 pi sqrt(a^3 / mu) [s] (e.g. Vallado, *Fundamentals of
    Astrodynamics and Applications*, 4th ed., eq. 1-27)."""
    return 2.0 * math.pi * math.sqrt(semi_major_m**3 / EARTH_MU_M3_S2)
