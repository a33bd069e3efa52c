"""Where things are, offline: the timescale, the Sun (DE421) and the satellite (SGP4).

Nothing is downloaded at run time. The UT1-UTC and leap-second tables are skyfield's
built-in ones (``builtin=True``); the Sun's position comes from JPL DE421 as shipped by the
``skyfield-data`` package (both loaded once per process); the satellite is an SGP4
propagator built from the scenario's TLE or mean elements.
"""

from __future__ import annotations

import functools
import math
import os
import warnings
from datetime import datetime

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..errors import MissionError
from .config import OrbitConfig
from .elements import kepler_period_s, parse_utc, semi_major_axis_m

__all__ = [
    "load_timescale",
    "load_ephemeris",
    "ephemeris_path",
    "sun_ra_dec_deg",
    "satellite_from_config",
    "start_time",
    "DE421_FILE",
]

DE421_FILE = "de421.bsp"


def _skyfield_data_dir() -> str:
    """The folder of data files shipped with ``skyfield-data`` (its expiry warning silenced)."""
    try:
        import skyfield_data
    except ImportError:  # pragma: no cover - a broken install
        raise MissionError("the package skyfield-data is not installed: pip install skyfield-data") from None
    with warnings.catch_warnings():
        # skyfield-data warns that its finals2000A.all has expired; we never read that file.
        warnings.simplefilter("ignore", RuntimeWarning)
        return skyfield_data.get_skyfield_data_path()


def ephemeris_path() -> str:
    """The path of the offline DE421 ephemeris file."""
    return os.path.join(_skyfield_data_dir(), DE421_FILE)


@functools.lru_cache(maxsize=1)
def load_timescale():
    """Skyfield's :class:`~skyfield.timelib.Timescale` from its built-in UT1 and leap-second tables.

    ``builtin=True`` never touches the network; its UT1 table is ample for eclipse and pass
    times (UT1 errors of a fraction of a second move the ground track by ~100 m).
    """
    from skyfield.api import load

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load.timescale(builtin=True)


@functools.lru_cache(maxsize=1)
def load_ephemeris():
    """The JPL DE421 ephemeris (1900-2050) from ``skyfield-data``, loaded without network.

    Every segment is read in before it is returned, so that processes forked afterwards never
    read the file (they would share its offset).

    Raises:
        MissionError: if the file is missing from the skyfield-data install.
    """
    from skyfield.api import Loader

    folder = _skyfield_data_dir()
    path = os.path.join(folder, DE421_FILE)
    if not os.path.isfile(path):
        raise MissionError(f"offline ephemeris {path} is missing: reinstall skyfield-data (pip install --force-reinstall skyfield-data)")
    # expire=False: never re-download, whatever the file's age.
    loader = Loader(folder, verbose=False, expire=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        kernel = loader(DE421_FILE)
    # jplephem reads each segment's header on first use with seek() + read() on the kernel's one
    # file object. A process forked after this (a sweep's workers) shares that file's offset with
    # its siblings, and two first uses at once read each other's bytes ("cannot reshape array",
    # "buffer is too small"). Read every header now: later evaluations only use the memory map,
    # which needs no offset.
    for segment in kernel.spk.segments:
        segment.compute(0.5 * (segment.start_jd + segment.end_jd))
    return kernel


def sun_ra_dec_deg(utc: datetime) -> tuple[float, float]:
    """The Sun's geocentric geometric right ascension and declination (GCRS) [deg] at ``utc``.

    Scenario authors use it to place an orbit's node relative to the Sun (a beta angle, a
    dawn-dusk orbit) with :func:`mission.orbit.geometry.raan_for_beta_deg`.
    """
    ts = load_timescale()
    eph = load_ephemeris()
    sun_m = (eph["sun"] - eph["earth"]).at(ts.from_datetime(utc)).position.m
    ra_deg = float(np.degrees(np.arctan2(sun_m[1], sun_m[0])) % 360.0)
    dec_deg = float(np.degrees(np.arcsin(sun_m[2] / np.linalg.norm(sun_m))))
    return ra_deg, dec_deg


def satellite_from_config(cfg: OrbitConfig):
    """A skyfield :class:`~skyfield.sgp4lib.EarthSatellite` from the TLE or the mean elements.

    Mean elements are handed to ``Satrec.sgp4init`` (WGS72, no drag) with the mean motion of
    Kepler's third law at ``a = R_earth + altitude_km``; SGP4 reads it as a Kozai mean motion,
    so the propagated mean radius differs from ``a`` by a few km (J2).
    """
    from sgp4.api import WGS72, Satrec
    from skyfield.api import EarthSatellite

    ts = load_timescale()
    if cfg.uses_tle:
        return EarthSatellite(cfg.tle_line1, cfg.tle_line2, "satellite", ts)
    # OrbitConfig.validate guarantees these for mean elements
    assert cfg.altitude_km is not None and cfg.inclination_deg is not None
    epoch_utc = cfg.epoch_utc or cfg.start_utc
    assert epoch_utc is not None
    epoch = parse_utc(epoch_utc, "orbit.epoch_utc")
    # sgp4init counts days from 1949 December 31 00:00 UT (Vallado et al., AIAA 2006-6753).
    ref = epoch.replace(year=1949, month=12, day=31, hour=0, minute=0, second=0, microsecond=0)
    epoch_days = (epoch - ref).total_seconds() / SECONDS_PER_DAY
    mean_motion_rad_min = 2.0 * math.pi / kepler_period_s(semi_major_axis_m(cfg.altitude_km)) * 60.0
    satrec = Satrec()
    satrec.sgp4init(
        WGS72,
        "i",
        99999,
        epoch_days,
        0.0,
        0.0,
        0.0,
        cfg.eccentricity or 0.0,
        math.radians(cfg.arg_perigee_deg or 0.0),
        math.radians(cfg.inclination_deg),
        math.radians(cfg.mean_anomaly_deg or 0.0),
        mean_motion_rad_min,
        math.radians(cfg.raan_deg or 0.0),
    )
    return EarthSatellite.from_satrec(satrec, ts)


def start_time(cfg: OrbitConfig, satellite=None):
    """The skyfield :class:`~skyfield.timelib.Time` of ``t_s = 0``: ``start_utc``, else the epoch."""
    ts = load_timescale()
    if cfg.start_utc is not None:
        return ts.from_datetime(parse_utc(cfg.start_utc, "orbit.start_utc"))
    if not cfg.uses_tle:
        assert cfg.epoch_utc is not None  # OrbitConfig.validate: mean elements need epoch_utc or start_utc
        return ts.from_datetime(parse_utc(cfg.epoch_utc, "orbit.epoch_utc"))
    return (satellite or satellite_from_config(cfg)).epoch
