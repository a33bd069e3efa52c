"""The reports read the run's orbit samples: drawing them propagates no orbit (issue 19)."""

from __future__ import annotations

import numpy as np
import pytest

from mission.engine.run import orbit_for, run_mission
from mission.scenario import load_scenario

from .conftest import SMOKE


@pytest.fixture(scope="module")
def flown():
    scenario = load_scenario(SMOKE)
    orbits = 2.0
    orbit = orbit_for(scenario, orbits)
    results = [run_mission(scenario, name, 0, orbits, orbit) for name in ("ha", "oracle")]
    return scenario, orbit, results


def _no_sgp4(monkeypatch):
    """Every SGP4 propagation (skyfield's one call into sgp4) raises from now on."""
    from skyfield.sgp4lib import EarthSatellite

    def refuse(self, t):
        raise AssertionError("the report propagated the orbit again")

    monkeypatch.setattr(EarthSatellite, "_position_and_velocity_TEME_km", refuse)


def test_the_guard_catches_a_propagation(flown, monkeypatch):
    # The check itself: with the guard on, a propagation fails.
    from tests.orbit.analytic import sgp4_track_at

    scenario = flown[0]
    _no_sgp4(monkeypatch)
    with pytest.raises(AssertionError, match="propagated"):
        sgp4_track_at(scenario.orbit, scenario.stations, np.array([0.0, 60.0]))


def test_the_mission_report_propagates_nothing(flown, monkeypatch, tmp_path):
    # The run's report as the mission job writes it (tables, figures, ground track, passes, key, CZML
    # where czml3 is installed), after the missions flew.
    from mission.reporting.mission_page import write_mission_outputs

    scenario, orbit, results = flown
    _no_sgp4(monkeypatch)
    figures = {p.name for p in write_mission_outputs(tmp_path, scenario, results, orbit, figures_too=True)}
    assert {"ground_track.png", "key.png"} <= figures, figures
    assert all((tmp_path / name).stat().st_size > 0 for name in ("passes.csv", "report.html", "summary.csv"))


def test_the_ground_track_and_czml_are_the_orbit_samples(flown, monkeypatch, tmp_path):
    # Their points are the orbit's own Earth-fixed samples, at their own times.
    from mission.orbit.geometry import geodetic_from_fixed
    from mission.reporting.czml import fixed_positions_m
    from mission.reporting.groundtrack import subsatellite_points

    _, orbit, _ = flown
    _no_sgp4(monkeypatch)
    t, lat, lon, height = subsatellite_points(orbit, 3600.0)
    n = len(t)
    assert t[-1] <= 3600.0 < orbit.t_s[n]
    for ours, direct in zip((lat, lon, height), geodetic_from_fixed(orbit.fixed_position_m[:n]), strict=True):
        np.testing.assert_array_equal(ours, direct)
    assert np.all((height > 3e5) & (height < 1e6))  # a LEO [m]
    tc, xyz = fixed_positions_m(orbit, 7200.0, 60.0)
    assert np.allclose(np.diff(tc)[:-1], 60.0) and tc[-1] == orbit.t_s[orbit.t_s <= 7200.0][-1]
    np.testing.assert_array_equal(xyz, orbit.fixed_position_m[np.searchsorted(orbit.t_s, tc)])


def test_the_key_reads_the_passes_from_the_record(monkeypatch):
    # leo over a day has passes: the link's samples across them come from the orbit's own samples.
    from mission.reporting.key import pass_geometry
    from mission.reporting.passes import pass_frame

    scenario = load_scenario("scenarios/leo.yaml")
    orbit = orbit_for(scenario, 16.0)
    passes = pass_frame(scenario, orbit)
    assert len(passes) > 0
    _no_sgp4(monkeypatch)
    geo = pass_geometry(scenario, orbit, passes)
    idx = [[s.name for s in scenario.stations].index(n) for n in passes.station]
    # At culmination the pass's station sees the satellite at the pass's own maximum elevation.
    np.testing.assert_allclose(geo.culmination_elevation_deg, passes.max_elevation_deg, atol=0.01)
    assert len(geo.t_s) > 0 and np.all(geo.elevation_deg[idx[0], slice(*geo.bounds[0])] > -1.0)
