"""The pass table's geometry and what each pass delivered, against independent calculations."""

import math

import numpy as np
import pandas as pd
import pytest

from mission.constants import EARTH_RADIUS_M
from mission.engine.run import orbit_for
from mission.reporting.groundtrack import small_circle, visibility_radius_deg
from mission.reporting.passes import pass_frame, pass_metrics
from mission.scenario import load_scenario
from mission.source.model import SourceModel
from tests.orbit.analytic import sgp4_track_at

from .conftest import SMOKE


@pytest.fixture(scope="module")
def smoke():
    return load_scenario(SMOKE)


def _unit(lat_deg, lon_deg):
    la, lo = np.radians(lat_deg), np.radians(lon_deg)
    return np.array([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)])


@pytest.mark.parametrize("altitude_km, min_elevation_deg", [(500.0, 10.0), (500.0, 0.0), (1200.0, 25.0)])
def test_visibility_circle_is_where_the_satellite_stands_at_the_minimum_elevation(altitude_km, min_elevation_deg):
    # Independent check on a spherical Earth: put the satellite above a point of the circle and
    # measure its elevation from the station as the angle between the line of sight and the horizon.
    r = visibility_radius_deg(altitude_km * 1e3, min_elevation_deg)
    lat, lon = small_circle(43.4755, 87.1767, r, n=7)
    station = EARTH_RADIUS_M * _unit(43.4755, 87.1767)
    for la, lo in zip(lat, lon, strict=True):
        sat = (EARTH_RADIUS_M + altitude_km * 1e3) * _unit(la, lo)
        sight = sat - station
        elevation = math.degrees(math.asin(np.dot(sight, station) / np.linalg.norm(sight) / np.linalg.norm(station)))
        assert elevation == pytest.approx(min_elevation_deg, abs=1e-6)


def test_culmination_is_the_highest_point_of_each_pass(smoke):
    orbit = orbit_for(smoke, 15.0)  # about a day: a dozen passes over the three stations
    table = pass_frame(smoke, orbit)
    assert len(table) >= 4
    # Independent of the orbit's refinement (cubics between 30 s samples): SGP4's own elevations at the
    # culmination and 2 s and 20 s either side.
    t = np.concatenate([[c - 20.0, c - 2.0, c, c + 2.0, c + 20.0] for c in table.culmination_s])
    el = sgp4_track_at(smoke.orbit, smoke.stations, t).elevation_deg
    for k, p in enumerate(orbit.passes[: len(table)]):
        far_before, before, peak, after, far_after = el[p.station_index, 5 * k : 5 * k + 5]
        assert peak == pytest.approx(p.max_elevation_deg, abs=0.02)  # the orbit's own refined peak [deg]
        assert peak > before > far_before and peak > after > far_after  # the peak to better than 2 s
        # A LEO pass is nearly symmetric about culmination: within 20 s of the rise/set midpoint.
        assert abs(table.culmination_s[k] - 0.5 * (p.start_s + p.end_s)) < 20.0


def test_pairs_and_uptime_per_pass_integrate_the_held_samples(smoke):
    rate = float(SourceModel.from_config(smoke.source, smoke.bench).photon_rate_for_brightness(1.0))
    t = np.arange(0.0, 1200.0, 60.0)
    rel = np.where((t >= 300) & (t < 420), 0.5, 0.95)  # two samples below 90 %: 120 s of the pass
    timeline = pd.DataFrame({"controller": "ha", "time_s": t, "brightness_rel": 1.0, "coupling_efficiency": 0.8, "pair_rate_rel": rel})
    passes = pd.DataFrame({"rise_s": [240.0], "set_s": [600.0]})
    m = pass_metrics(passes, timeline, smoke, ["ha"], duration_s=1200.0)
    assert m.pairs[0] == pytest.approx(rate * 0.8 * 360.0, rel=1e-12)  # rate x efficiency x 360 s
    assert m.uptime[0] == pytest.approx(1 - 120.0 / 360.0, rel=1e-12)
