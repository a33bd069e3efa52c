"""Orbit and station scenario sections: defaults, and bad input rejected with a useful message."""

from __future__ import annotations

import dataclasses

import pytest

from mission.errors import ScenarioError
from mission.orbit.config import (
    MICIUS_START_UTC,
    MICIUS_STATIONS,
    MICIUS_TLE_LINE1,
    MICIUS_TLE_LINE2,
    OrbitConfig,
    StationConfig,
)
from mission.schema import parse, spec


@dataclasses.dataclass(frozen=True)
class _Section:
    """A stand-in for the scenario's top level: an orbit and a list of stations."""

    orbit: OrbitConfig = spec(doc="orbit", factory=OrbitConfig)
    stations: tuple[StationConfig, ...] = spec(doc="ground stations", factory=tuple)


def test_default_orbit_is_micius_from_the_reference():
    orbit = parse(OrbitConfig, None, "orbit")
    assert orbit.uses_tle
    assert (orbit.tle_line1, orbit.tle_line2) == (MICIUS_TLE_LINE1, MICIUS_TLE_LINE2)
    assert orbit.start_utc == MICIUS_START_UTC == "2017-05-22T00:00:00Z"


def test_mean_elements_are_accepted_and_keep_start_unset():
    orbit = parse(OrbitConfig, {"altitude_km": 500, "inclination_deg": "97.4", "epoch_utc": "2017-05-22T00:00:00Z"}, "orbit")
    assert not orbit.uses_tle and orbit.tle_line1 is None
    assert orbit.altitude_km == 500.0 and orbit.inclination_deg == 97.4
    assert orbit.start_utc is None  # defaults to the epoch


def test_micius_stations_match_the_reference_table():
    # shared/reference/micius.md, "Ground stations".
    names = [s.name for s in MICIUS_STATIONS]
    assert names == ["Nanshan", "Delingha", "Xinglong"]
    assert MICIUS_STATIONS[1].latitude_deg == 37.378 and MICIUS_STATIONS[1].altitude_m == 3153.0
    assert all(s.min_elevation_deg == 10.0 for s in MICIUS_STATIONS)


def test_negative_altitude_names_the_field_and_value():
    with pytest.raises(ScenarioError, match=r"orbit\.altitude_km=-500(\.0)?: must be > 0"):
        parse(OrbitConfig, {"altitude_km": -500, "inclination_deg": 97.4, "start_utc": MICIUS_START_UTC}, "orbit")


def test_altitude_below_150_km_would_decay():
    with pytest.raises(ScenarioError, match=r"orbit\.altitude_km=100(\.0)?: .*would decay within days"):
        parse(OrbitConfig, {"altitude_km": 100, "inclination_deg": 51.6, "start_utc": MICIUS_START_UTC}, "orbit")


def test_eccentricity_with_perigee_inside_the_earth():
    # a = 6878 km, e = 0.1: perigee radius 6190 km, 188 km below the surface.
    with pytest.raises(ScenarioError, match=r"orbit\.eccentricity=0\.1: puts perigee at -188 km altitude \(inside the Earth\)"):
        parse(OrbitConfig, {"altitude_km": 500, "inclination_deg": 97.4, "eccentricity": 0.1, "start_utc": MICIUS_START_UTC}, "orbit")


def test_eccentricity_one_is_rejected_by_its_bound():
    with pytest.raises(ScenarioError, match=r"orbit\.eccentricity=1(\.0)?: must be >= 0 and < 1"):
        parse(OrbitConfig, {"altitude_km": 500, "inclination_deg": 97.4, "eccentricity": 1}, "orbit")


def test_broken_tle_checksum_names_line1_and_quotes_sgp4():
    broken = MICIUS_TLE_LINE1[:-1] + "4"  # the true checksum is 5
    with pytest.raises(ScenarioError, match=r"orbit\.tle_line1='1 41731U.*9994': sgp4 rejects it: .*checksum as 4 but in fact tallies to 5"):
        parse(OrbitConfig, {"tle_line1": broken, "tle_line2": MICIUS_TLE_LINE2}, "orbit")


def test_malformed_tle_line2_is_named():
    # A truncated line (issue 12: accepted silently before) is caught by its length, before sgp4 parses it.
    with pytest.raises(ScenarioError, match=r"orbit\.tle_line2=.*: a TLE line has 69 columns, this one 25"):
        parse(OrbitConfig, {"tle_line1": MICIUS_TLE_LINE1, "tle_line2": "2 41731 097.3684 058.8057"}, "orbit")
    bad_digit = MICIUS_TLE_LINE2[:10] + "X" + MICIUS_TLE_LINE2[11:]  # 69 columns, not a number where one must be
    with pytest.raises(ScenarioError, match=r"orbit\.tle_line2=.*sgp4 rejects it"):
        parse(OrbitConfig, {"tle_line1": MICIUS_TLE_LINE1, "tle_line2": bad_digit}, "orbit")


def test_a_tle_whose_mean_motion_is_no_earth_orbit_is_refused():
    # Mean motion 0 rev/day (issue 12: a traceback deep in the engine before): one line naming line 2.
    line2 = MICIUS_TLE_LINE2[:52] + " 0.00000000" + MICIUS_TLE_LINE2[63:68]
    from sgp4.io import compute_checksum

    line2 += str(compute_checksum(line2))
    with pytest.raises(ScenarioError, match=r"orbit\.tle_line2=.*sgp4 cannot read its elements \(ZeroDivisionError\); check the mean motion"):
        parse(OrbitConfig, {"tle_line1": MICIUS_TLE_LINE1, "tle_line2": line2}, "orbit")


def test_tle_and_elements_together_are_ambiguous():
    with pytest.raises(ScenarioError, match=r"orbit\.altitude_km=500(\.0)?: give either a TLE .* not both"):
        parse(OrbitConfig, {"tle_line1": MICIUS_TLE_LINE1, "tle_line2": MICIUS_TLE_LINE2, "altitude_km": 500}, "orbit")


def test_elements_without_altitude_say_what_is_missing():
    with pytest.raises(ScenarioError, match=r"orbit\.altitude_km is missing: mean elements \(inclination_deg was given\)"):
        parse(OrbitConfig, {"inclination_deg": 97.4}, "orbit")


def test_elements_need_an_epoch_or_a_start():
    with pytest.raises(ScenarioError, match=r"orbit\.epoch_utc is missing: mean elements need epoch_utc or start_utc"):
        parse(OrbitConfig, {"altitude_km": 500, "inclination_deg": 97.4}, "orbit")


def test_bad_iso_date_is_named():
    with pytest.raises(ScenarioError, match=r"orbit\.start_utc='22/05/2017': expected an ISO 8601 UTC date-time"):
        parse(OrbitConfig, {"start_utc": "22/05/2017"}, "orbit")


def test_station_latitude_120_names_its_list_index():
    data = {"stations": [{"name": "Nowhere", "latitude_deg": 120, "longitude_deg": 10}]}
    with pytest.raises(ScenarioError, match=r"stations\[0\]\.latitude_deg=120(\.0)?: must be >= -90 and <= 90"):
        parse(_Section, data)


def test_station_defaults_and_empty_name():
    station = parse(StationConfig, {"name": "Graz", "latitude_deg": 47.07, "longitude_deg": 15.49}, "stations[0]")
    assert station.altitude_m == 0.0 and station.min_elevation_deg == 10.0
    with pytest.raises(ScenarioError, match=r"stations\[1\]\.name='  ': give the station a non-empty name"):
        parse(StationConfig, {"name": "  ", "latitude_deg": 0, "longitude_deg": 0}, "stations[1]")
