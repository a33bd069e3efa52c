"""The offline timescale and ephemeris load without any network access."""

from __future__ import annotations

import socket
import warnings
from datetime import datetime, timezone

import numpy as np
import pytest

from mission.errors import MissionError
from mission.orbit import ephemeris


@pytest.fixture
def no_network(monkeypatch):
    """Make every socket connection fail, and forget the cached loaders so that they reload."""

    def refuse(*args, **kwargs):
        raise OSError("network access attempted during an offline test")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)
    ephemeris.load_timescale.cache_clear()
    ephemeris.load_ephemeris.cache_clear()
    yield
    ephemeris.load_timescale.cache_clear()
    ephemeris.load_ephemeris.cache_clear()


def _almanac_sun(jd_ut: float) -> tuple[float, float, float]:
    """The Sun's apparent RA, declination [deg] and distance [AU] from the Astronomical
    Almanac's low-precision formulae (section C, "Low precision formulas for the Sun":
    0.01 deg in 1950-2050), as an independent check of the DE421 file."""
    n = jd_ut - 2451545.0
    mean_lon = np.radians(280.460 + 0.9856474 * n)
    g = np.radians(357.528 + 0.9856003 * n)
    lam = mean_lon + np.radians(1.915 * np.sin(g) + 0.020 * np.sin(2 * g))
    eps = np.radians(23.439 - 0.0000004 * n)
    ra = np.degrees(np.arctan2(np.cos(eps) * np.sin(lam), np.cos(lam))) % 360.0
    dec = np.degrees(np.arcsin(np.sin(eps) * np.sin(lam)))
    dist = 1.00014 - 0.01671 * np.cos(g) - 0.00014 * np.cos(2 * g)
    return float(ra), float(dec), float(dist)


def test_loaders_work_offline_and_quietly(no_network):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the expired-finals warning must not leak out
        ts = ephemeris.load_timescale()
        eph = ephemeris.load_ephemeris()
    assert ephemeris.ephemeris_path().endswith("de421.bsp")
    t = ts.utc(2017, 5, 22)
    ra, dec, dist = eph["earth"].at(t).observe(eph["sun"]).apparent().radec(epoch="date")
    ra_ref, dec_ref, dist_ref = _almanac_sun(t.ut1)
    assert abs(ra.hours * 15.0 - ra_ref) < 0.02 and abs(dec.degrees - dec_ref) < 0.02  # deg
    assert abs(dist.au - dist_ref) < 1e-4  # 15,000 km
    assert ephemeris.load_ephemeris() is eph  # cached


def test_sun_direction_for_scenario_authors():
    # GCRS (J2000 axes) differs from the almanac's equator of date by 17 years of precession
    # (~0.06 deg in declination, 0.24 deg in RA here) and by aberration (0.006 deg).
    ra_deg, dec_deg = ephemeris.sun_ra_dec_deg(datetime(2017, 5, 22, tzinfo=timezone.utc))
    ra_ref, dec_ref, _ = _almanac_sun(2457895.5)  # 2017-05-22 00:00 UT
    assert abs(dec_deg - dec_ref) < 0.1
    assert abs(ra_deg - ra_ref) < 0.35


def test_missing_ephemeris_file_is_a_clear_mission_error(monkeypatch, tmp_path):
    monkeypatch.setattr(ephemeris, "_skyfield_data_dir", lambda: str(tmp_path))
    ephemeris.load_ephemeris.cache_clear()
    try:
        with pytest.raises(MissionError, match=r"offline ephemeris .*de421\.bsp is missing: reinstall skyfield-data"):
            ephemeris.load_ephemeris()
    finally:
        ephemeris.load_ephemeris.cache_clear()


def test_loaded_ephemeris_never_reads_its_file_again():
    """After load_ephemeris() a position reads the memory map only, never the file object.

    A sweep's workers are forked after the ephemeris is loaded and share the file's offset: a
    seek() + read() in two of them at once read each other's bytes (a worker failed with
    "cannot reshape array of size 144320 into shape (0,0)"). Every body any run asks for,
    at the start, middle and end of DE421, must come without a read.
    """
    from mission.orbit.ephemeris import load_ephemeris, load_timescale

    eph, ts = load_ephemeris(), load_timescale()
    daf = eph.spk.daf

    class NoReads:
        def __getattr__(self, name):
            raise AssertionError(f"the ephemeris file was used after loading ({name})")

    saved, daf.file = daf.file, NoReads()
    try:
        for jd in (2415020.5 + 1, 2451545.0, 2469807.5 - 1):
            t = ts.tt_jd(jd)
            for body in ("sun", "moon", "earth"):
                assert np.all(np.isfinite(eph[body].at(t).position.m))
    finally:
        daf.file = saved
