"""The propagated track: period, eclipses, passes and events against independent references."""

from __future__ import annotations

import math
import time
from datetime import datetime, timezone

import numpy as np
import pytest

from mission.constants import EARTH_RADIUS_M
from mission.orbit import ephemeris, geometry, track
from mission.orbit.config import MICIUS_START_UTC, MICIUS_STATIONS, OrbitConfig, StationConfig
from mission.orbit.elements import kepler_period_s

from .analytic import cylindrical_eclipse_fraction, sgp4_track_at

DAY_S = 86400.0
ONE_PERCENT = 0.01
MICIUS = OrbitConfig()  # the Micius TLE of shared/reference/micius.md, start 2017-05-22 00:00 UTC
START = datetime(2017, 5, 22, tzinfo=timezone.utc)


@pytest.fixture(scope="module")
def micius_day() -> track.OrbitTrack:
    return track.compute_track(MICIUS, MICIUS_STATIONS, DAY_S, 30.0)


def _sun_synchronous_500km(beta_deg: float, start_utc: str = MICIUS_START_UTC, ascending_sunlit: bool = True):
    """A circular 500 km orbit at i = 97.4 deg (sun-synchronous at that height) with a given beta."""
    ra, dec = ephemeris.sun_ra_dec_deg(datetime.fromisoformat(start_utc.replace("Z", "+00:00")))
    raan = geometry.raan_for_beta_deg(97.4, beta_deg, ra, dec, ascending_sunlit)
    return OrbitConfig(altitude_km=500.0, inclination_deg=97.4, raan_deg=raan, start_utc=start_utc)


def _full(intervals, tr):
    """The intervals that start and end inside the track (not clipped at its ends)."""
    return [(s, e) for s, e in intervals if s > tr.t_s[0] and e < tr.t_s[-1]]


def _nodal_period_s(tr: track.OrbitTrack) -> float:
    """The mean time between ascending-node crossings (z from - to +, refined by interpolation)."""
    z = tr.position_m[:, 2]
    rising = np.flatnonzero((z[:-1] < 0) & (z[1:] >= 0))
    times = [np.interp(0.0, z[i : i + 2], tr.t_s[i : i + 2]) for i in rising]
    return float(np.mean(np.diff(times)))


# --- period ---------------------------------------------------------------------------------

# Kepler's third law T = 2 pi sqrt(a^3 / mu), mu = 3.986004418e14 m^3/s^2 (WGS84, NIMA TR8350.2),
# with a = the track's mean geocentric radius. The nodal period differs from it because of J2:
# the perigee and mean-anomaly rates change the draconic rate by (3/4) J2 (R/a)^2 (8 cos^2 i - 2)
# (Vallado, 4th ed., eq. 9-41), +7 s at i = 97.4 deg, -4 s at 51.6 deg, while the mean radius
# sits a few km below the mean semi-major axis (J2 short-period terms), which pulls the other
# way; drag over a day (Micius ndot = 6e-6 rev/day^2) moves it by < 0.01 s. Net: a few seconds.
TEN_SECONDS = 10.0


def test_micius_period_against_kepler(micius_day):
    # TLE mean motion 15.24146399 rev/day: 86400 / 15.24146399 = 5668.75 s = 94.48 min (micius.md: ~94.5 min).
    assert micius_day.period_s == pytest.approx(86400 / 15.24146399, abs=0.01)
    mean_radius_m = float(np.linalg.norm(micius_day.position_m, axis=1).mean())
    nodal_s = _nodal_period_s(micius_day)
    assert abs(nodal_s - kepler_period_s(mean_radius_m)) < TEN_SECONDS
    assert abs(nodal_s - micius_day.period_s) < TEN_SECONDS


@pytest.mark.parametrize("altitude_km, inclination_deg", [(500.0, 97.4), (420.0, 51.6)])
def test_mean_elements_period_against_kepler(altitude_km, inclination_deg):
    cfg = OrbitConfig(altitude_km=altitude_km, inclination_deg=inclination_deg, start_utc=MICIUS_START_UTC)
    tr = track.compute_track(cfg, (), DAY_S, 30.0)
    # The mean motion is Kepler's for a = R + h, by construction.
    assert tr.period_s == pytest.approx(kepler_period_s(EARTH_RADIUS_M + altitude_km * 1e3), abs=1e-6)
    mean_radius_m = float(np.linalg.norm(tr.position_m, axis=1).mean())
    assert abs(mean_radius_m - (EARTH_RADIUS_M + altitude_km * 1e3)) < 5e3  # SGP4's Kozai reading of n: < 5 km
    assert abs(_nodal_period_s(tr) - kepler_period_s(mean_radius_m)) < TEN_SECONDS


def test_micius_altitude_at_start_matches_reference(micius_day):
    # micius.md: "altitude ~ 482 km at 2017-05-22 00:00 UTC" (geocentric radius minus R_earth);
    # the geodetic height there (64.5 deg N, where the ellipsoid is 17 km lower) is 499 km.
    assert abs(np.linalg.norm(micius_day.position_m[0]) - EARTH_RADIUS_M - 482e3) < 1e3
    assert abs(micius_day.altitude_m[0] - 499e3) < 1e3


# --- eclipses -------------------------------------------------------------------------------

# The eclipse (sunlit fraction < 0.5: umbra plus half of each penumbra) is compared with the
# cylindrical shadow, whose edge the half-penumbra point follows to ~100 m (test_geometry).
# The formula assumes a circular orbit at a uniform rate; we feed it the beta angle at mid-eclipse
# and the track's mean radius during the eclipse. The residual (0.2-0.5 %) is SGP4's J2 radius
# and rate variation, which the formula ignores, and for Micius its eccentricity 0.0014 (the
# angular rate varies by +-2e = +-0.28 %); design/orbit_shadow.md tabulates them. Penumbra crossings measured with these orbits:
# 8.3 s each at beta = 0, 9.9 s at 30 deg, 23 s at 60 deg, 42 s at -65 deg (each eclipse has two).
PENUMBRA_S = {0.0: 8.3, 30.0: 9.9, 60.0: 23.2, -65.0: 41.7}


def _check_eclipses_against_cylinder(tr, eclipses):
    radius_m = np.linalg.norm(tr.position_m, axis=1)
    for start_s, end_s in eclipses:
        inside = (tr.t_s >= start_s) & (tr.t_s <= end_s)
        beta_deg = np.interp(0.5 * (start_s + end_s), tr.t_s, tr.beta_deg)
        altitude_m = radius_m[inside].mean() - EARTH_RADIUS_M
        expected_s = cylindrical_eclipse_fraction(altitude_m, beta_deg) * tr.period_s
        assert abs((end_s - start_s) / expected_s - 1.0) < ONE_PERCENT, (start_s, end_s - start_s, expected_s)


@pytest.mark.parametrize("beta_deg", sorted(PENUMBRA_S))
def test_eclipse_duration_against_cylinder(beta_deg):
    tr = track.compute_track(_sun_synchronous_500km(beta_deg), (), 6 * 3600.0, 30.0)
    assert abs(tr.beta_deg.mean() - beta_deg) < 0.5  # the node placement works (TEME vs GCRS: < 0.3 deg)
    eclipses = _full(track.eclipse_intervals(tr), tr)
    assert len(eclipses) >= 3
    _check_eclipses_against_cylinder(tr, eclipses)
    penumbrae = _full(track.penumbra_intervals(tr), tr)
    assert len(penumbrae) >= 2 * len(eclipses)
    for start_s, end_s in penumbrae:
        assert abs((end_s - start_s) - PENUMBRA_S[beta_deg]) < 0.5  # half a second


def test_micius_eclipses(micius_day):
    eclipses = _full(track.eclipse_intervals(micius_day), micius_day)
    assert len(eclipses) == 15  # one per orbit: 15.24 rev/day
    _check_eclipses_against_cylinder(micius_day, eclipses)
    durations_min = np.array([e - s for s, e in eclipses]) / 60.0
    assert np.all(np.abs(durations_min - 35.83) < 0.05)  # beta = -2.6 deg on 2017-05-22
    assert abs(micius_day.beta_deg[0] - (-2.6)) < 0.1
    for start_s, end_s in _full(track.penumbra_intervals(micius_day), micius_day):
        assert abs((end_s - start_s) - 8.4) < 0.2


def test_oblate_earth_shortens_the_micius_eclipse():
    # design/orbit_shadow.md: Micius enters the shadow at 47 deg N and leaves at 82 deg S, where
    # the WGS84 silhouette lies ~19 km inside the equatorial sphere; at 0.7 s/km the eclipse
    # is ~13 s shorter. Counted on a 0.5 s grid around the first eclipse (1050-3200 s).
    step_s = 0.5
    fine = sgp4_track_at(MICIUS, (), np.arange(900.0, 3400.0, step_s))
    oblate = geometry.sunlit_fraction(fine.position_m, fine.sun_position_m, earth_flattening=1 / 298.257223563)
    assert np.all(oblate >= fine.sunlit_fraction)
    shorter_s = step_s * (np.count_nonzero(fine.sunlit_fraction < 0.5) - np.count_nonzero(oblate < 0.5))
    assert abs(shorter_s - 13.0) < 1.0


def test_crossings_refined_from_30s_samples_match_a_1s_grid(micius_day):
    fine = track.compute_track(MICIUS, (), 3 * 3600.0, 1.0)
    coarse = [iv for iv in track.eclipse_intervals(micius_day) if iv[1] < 3 * 3600.0]
    assert np.max(np.abs(np.array(coarse) - np.array(track.eclipse_intervals(fine)[: len(coarse)]))) < 0.01
    pen_coarse = [iv for iv in track.penumbra_intervals(micius_day) if iv[1] < 3 * 3600.0]
    pen_fine = track.penumbra_intervals(fine)[: len(pen_coarse)]
    assert np.max(np.abs(np.array(pen_coarse) - np.array(pen_fine))) < 0.01  # 10 ms


def test_dawn_dusk_orbit_in_summer_has_no_eclipse():
    # RAAN 90 deg west of the Sun (ascending node at 06:00 local time) at the June solstice:
    # beta = -(i - dec) = -74 deg, beyond beta* = 68 deg at 500 km, so never in shadow.
    start = "2017-06-21T00:00:00Z"
    ra, _ = ephemeris.sun_ra_dec_deg(datetime(2017, 6, 21, tzinfo=timezone.utc))
    cfg = OrbitConfig(altitude_km=500.0, inclination_deg=97.4, raan_deg=(ra - 90.0) % 360, start_utc=start)
    tr = track.compute_track(cfg, (), DAY_S, 30.0)
    beta_star = np.degrees(np.arcsin(EARTH_RADIUS_M / (EARTH_RADIUS_M + 500e3)))  # no eclipse beyond it [deg]
    assert np.all(np.abs(tr.beta_deg) > beta_star)
    assert track.eclipse_intervals(tr) == [] and track.penumbra_intervals(tr) == []
    assert np.all(tr.sunlit_fraction == 1.0)


def test_iss_like_orbit_eclipses_up_to_36_minutes():
    # ISS, 420 km at 51.6 deg with the Sun in the orbit plane: 35.9 min of a 92.6 min orbit
    # (cylindrical formula; NASA quotes ~36 min of night per ISS orbit at its longest).
    ra, dec = ephemeris.sun_ra_dec_deg(START)
    cfg = OrbitConfig(altitude_km=420.0, inclination_deg=51.6, raan_deg=geometry.raan_for_beta_deg(51.6, 0.0, ra, dec), start_utc=MICIUS_START_UTC)
    tr = track.compute_track(cfg, (), DAY_S, 30.0)
    durations_min = np.array([e - s for s, e in _full(track.eclipse_intervals(tr), tr)]) / 60.0
    assert 35.5 < durations_min.max() < 36.5
    assert np.all(durations_min <= 36.5)


# --- passes ---------------------------------------------------------------------------------


def test_passes_match_skyfield_find_events(micius_day):
    # The independent reference: skyfield's own EarthSatellite.find_events (bisection to 0.5 s,
    # skyfield/sgp4lib.py), from the same TLE and station coordinates, over the same day.
    from skyfield.api import wgs84

    sat = track.satellite_from_config(MICIUS)
    t0 = track.start_time(MICIUS, sat)
    t1 = ephemeris.load_timescale().tt_jd(t0.tt + 1.0)
    for k, station in enumerate(MICIUS_STATIONS):
        topos = wgs84.latlon(station.latitude_deg, station.longitude_deg, elevation_m=station.altitude_m)
        times, kinds = sat.find_events(topos, t0, t1, altitude_degrees=station.min_elevation_deg)
        seconds = (times.tt - t0.tt) * DAY_S
        ours = track.passes(micius_day, k)
        assert [p.start_s for p in ours] == pytest.approx(seconds[kinds == 0], abs=2.0)  # two seconds
        assert [p.end_s for p in ours] == pytest.approx(seconds[kinds == 2], abs=2.0)
        culminations = (sat - topos).at(times[kinds == 1]).altaz()[0].degrees
        assert [p.max_elevation_deg for p in ours] == pytest.approx(culminations, abs=0.1)


def test_elevation_matches_skyfield_altaz(micius_day):
    from skyfield.api import wgs84

    sat = track.satellite_from_config(MICIUS)
    t0 = track.start_time(MICIUS, sat)
    idx = np.arange(0, len(micius_day), 97)
    t = ephemeris.load_timescale().tt_jd(t0.tt + micius_day.t_s[idx] / DAY_S)
    station = MICIUS_STATIONS[2]
    topos = wgs84.latlon(station.latitude_deg, station.longitude_deg, elevation_m=station.altitude_m)
    reference = (sat - topos).at(t).altaz()[0].degrees
    assert np.max(np.abs(micius_day.elevation_deg[2, idx] - reference)) < 1e-4  # IAU 2000B vs 2000A nutation


def test_micius_passes_are_a_few_minutes(micius_day):
    # Horizon geometry: above 10 deg from 500 km, the Earth central angle is
    # acos(R cos(10 deg) / (R + h)) - 10 deg = 14.0 deg, so an overhead pass lasts at most
    # 2 * 14.0 / 360 * 94.5 min = 7.4 min; Micius's night passes were ~5 min (Yin et al. 2017).
    lam = math.acos(EARTH_RADIUS_M * math.cos(math.radians(10)) / (EARTH_RADIUS_M + 500e3)) - math.radians(10)
    longest_s = 2 * lam / (2 * math.pi) * micius_day.period_s
    assert longest_s / 60 == pytest.approx(7.4, abs=0.1)
    for k in range(len(MICIUS_STATIONS)):
        ps = track.passes(micius_day, k)
        assert 2 <= len(ps) <= 5
        assert all(0 < p.duration_s < longest_s + 30 for p in ps)
        night = [p for p in ps if p.in_eclipse]
        assert night and max(p.duration_s for p in night) > 3 * 60
    # A lower mask lengthens passes; an impossible one removes them.
    assert sum(p.duration_s for p in track.passes(micius_day, 0, 5.0)) > sum(p.duration_s for p in track.passes(micius_day, 0))
    assert track.passes(micius_day, 0, 89.9) == []


# --- events, chunks, speed ------------------------------------------------------------------


def test_events_are_sorted_and_alternate(micius_day):
    evs = track.events(micius_day, MICIUS_STATIONS)
    assert [e.t_s for e in evs] == sorted(e.t_s for e in evs)
    assert {e.kind for e in evs} == {"eclipse_start", "eclipse_end", "pass_start", "pass_end"}
    eclipse = [e.kind for e in evs if e.kind.startswith("eclipse")]
    assert all(a != b for a, b in zip(eclipse, eclipse[1:]))
    for station in MICIUS_STATIONS:
        kinds = [e.kind for e in evs if e.detail == station.name]
        assert kinds == ["pass_start", "pass_end"] * (len(kinds) // 2)
    assert evs == track.events(micius_day)  # the stations recorded in the track


def test_chunks_reproduce_the_whole_track():
    whole = track.compute_track(MICIUS, MICIUS_STATIONS, 2 * DAY_S, 30.0)
    chunks = list(track.iter_tracks(MICIUS, MICIUS_STATIONS, 2 * DAY_S, 30.0, chunk_s=DAY_S / 2))
    assert len(chunks) == 4
    assert all(a.t_s[-1] == b.t_s[0] for a, b in zip(chunks, chunks[1:]))  # shared boundary samples
    np.testing.assert_allclose(np.concatenate([c.position_m[:-1] for c in chunks] + [chunks[-1].position_m[-1:]]), whole.position_m, atol=1e-6)
    joined = [e for c in chunks for e in track.events(c)]
    reference = track.events(whole)
    assert [(e.kind, e.detail) for e in joined] == [(e.kind, e.detail) for e in reference]
    # A crossing near a chunk edge is refined from fewer samples: still well under a second.
    assert np.max(np.abs(np.array([e.t_s for e in joined]) - [e.t_s for e in reference])) < 0.05


def test_a_day_at_30s_is_fast():
    track.compute_track(MICIUS, MICIUS_STATIONS, 600.0, 30.0)  # load the ephemeris first
    begin = time.perf_counter()
    tr = track.compute_track(MICIUS, MICIUS_STATIONS, DAY_S, 30.0)
    elapsed_s = time.perf_counter() - begin
    assert len(tr) == 2881 and tr.elevation_deg.shape == (3, 2881)
    assert elapsed_s < 0.5, f"a simulated day took {elapsed_s:.2f} s"


def test_track_shapes_and_bounds(micius_day):
    n = len(micius_day)
    assert micius_day.position_m.shape == micius_day.velocity_m_s.shape == micius_day.sun_position_m.shape == (n, 3)
    assert micius_day.t_s[0] == 0.0 and micius_day.t_s[-1] == DAY_S
    assert np.all((micius_day.sunlit_fraction >= 0) & (micius_day.sunlit_fraction <= 1))
    assert micius_day.station_names == ("Nanshan", "Delingha", "Xinglong")
    assert micius_day.start_utc.startswith("2017-05-22T00:00:00")
    speed = np.linalg.norm(micius_day.velocity_m_s, axis=1)
    assert np.all(np.abs(speed - 7.61e3) < 30.0)  # vis-viva at 6873 km: sqrt(mu / r) = 7.615 km/s


def test_no_stations_and_uneven_end():
    tr = track.compute_track(MICIUS, (), 100.0, 30.0)
    assert tr.t_s.tolist() == [0.0, 30.0, 60.0, 90.0, 100.0]
    assert tr.elevation_deg.shape == (0, 5)
    with pytest.raises(ValueError, match="duration_s=-1"):
        track.compute_track(MICIUS, (), -1.0)
    with pytest.raises(ValueError, match="strictly between 0 and 1"):
        track.eclipse_intervals(tr, 1.0)


def test_tle_start_defaults_to_the_tle_epoch():
    from mission.orbit.config import MICIUS_TLE_LINE1, MICIUS_TLE_LINE2
    from mission.schema import parse

    cfg = parse(OrbitConfig, {"tle_line1": MICIUS_TLE_LINE1, "tle_line2": MICIUS_TLE_LINE2}, "orbit")
    assert cfg.start_utc is None
    # Epoch 17141.87236700: day 141 of 2017 (21 May) at 0.872367 d = 20:56:12.5 UTC.
    year, month, day, hour, minute, second = track.start_time(cfg).utc
    assert (year, month, day, hour, minute) == (2017, 5, 21, 20, 56) and abs(second - 12.51) < 0.01


def test_start_defaults_to_the_epoch():
    cfg = OrbitConfig(altitude_km=600.0, inclination_deg=60.0, epoch_utc="2018-01-01T12:00:00Z")
    sat = track.satellite_from_config(cfg)
    assert track.start_time(cfg, sat).utc_strftime("%Y-%m-%dT%H:%M:%S") == "2018-01-01T12:00:00"
    assert abs(sat.epoch.tt - track.start_time(cfg, sat).tt) * DAY_S < 1e-3
    station = StationConfig(name="Graz", latitude_deg=47.07, longitude_deg=15.49, altitude_m=490.0)
    tr = track.compute_track(cfg, (station,), 3600.0)
    assert tr.start_utc.startswith("2018-01-01T12:00:00")
