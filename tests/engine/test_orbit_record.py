"""The link reads the satellite from the run's own orbit record (issue 19): the Earth-fixed samples,
interpolated, against skyfield's SGP4 at the very instants, and each station's view of them against
skyfield's own topocentric altitude and distance (an independent computation of the same geometry)."""

from __future__ import annotations

import numpy as np
import pytest

from mission.engine import orbit_for
from mission.orbit.ephemeris import load_timescale, satellite_from_config, start_time
from mission.reporting.key import station_views
from mission.scenario import load_scenario


@pytest.fixture(scope="module", params=["leo", "iss_like"])
def flown(request):
    sc = load_scenario(f"scenarios/{request.param}.yaml")
    orbit = orbit_for(sc, 4.0)
    rng = np.random.default_rng(7)
    t = np.concatenate([[0.0, orbit.t_s[-1]], rng.uniform(0.0, orbit.t_s[-1], 200)])
    return sc, orbit, t


def _skyfield(sc, t_s):
    """The satellite straight from skyfield's SGP4 at ``t_s`` (its own ITRS frame), and skyfield's Time."""
    from skyfield.framelib import itrs

    ts = load_timescale()
    t0 = start_time(sc.orbit)
    t = ts.tt_jd(t0.whole, t0.tt_fraction + np.asarray(t_s) / 86400.0)
    sat = satellite_from_config(sc.orbit)
    return sat, t, sat.at(t).frame_xyz(itrs).m.T


def test_the_interpolated_position_is_where_sgp4_puts_the_satellite(flown):
    # Degree-5 Lagrange through 30-s samples: the error bound (h^6 |x^(6)| / 720, |x^(6)| ~ w^6 r with
    # w ~ 1.2e-3 rad/s) is ~1e-4 m; 1 cm leaves room for the ends of the run (one-sided stencils).
    sc, orbit, t = flown
    _, _, ref = _skyfield(sc, t)
    assert np.abs(orbit.fixed_position_at(t) - ref).max() < 0.01  # [m]


def test_each_station_sees_the_record_as_skyfield_does(flown):
    # skyfield's (satellite - station).at(t).altaz(): elevation above the WGS84 normal and the distance.
    from skyfield.api import wgs84

    sc, orbit, t = flown
    sat, tt, _ = _skyfield(sc, t)
    el, rng = station_views(sc, orbit.fixed_position_at(t))
    for k, st in enumerate(sc.stations):
        alt, _, dist = (sat - wgs84.latlon(st.latitude_deg, st.longitude_deg, elevation_m=st.altitude_m)).at(tt).altaz()
        assert np.abs(el[k] - alt.degrees).max() < 1e-3  # [deg]: 3.6 arcsec
        assert np.abs(rng[k] - dist.m).max() < 1.0  # [m] over 500-10 000 km


def test_a_record_without_positions_is_refused(flown):
    import dataclasses

    _, orbit, t = flown
    with pytest.raises(ValueError, match="no Earth-fixed positions"):
        dataclasses.replace(orbit, fixed_position_m=None).fixed_position_at(t)
