"""A timeline row's sunlit fraction is the one at its own time (issue 20), against an independent
shadow calculation: the satellite straight from skyfield's SGP4 and the Sun from DE421 at the rows'
own instants, in Vallado's cylindrical shadow (*Fundamentals of Astrodynamics and Applications*,
4th ed., Algorithm 34), away from the ~9-s penumbra crossings."""

import numpy as np
import pandas as pd

from mission.engine import orbit_for, run_mission
from mission.orbit.ephemeris import load_ephemeris, load_timescale
from mission.scenario import load_scenario


def _cylindrical_sunlit(sc, t_s):
    from skyfield.api import EarthSatellite

    ts = load_timescale()
    sat = EarthSatellite(sc.orbit.tle_line1, sc.orbit.tle_line2, ts=ts)
    t0 = ts.from_datetime(pd.Timestamp(sc.orbit.start_utc).to_pydatetime())
    t = ts.tt_jd(t0.tt + np.asarray(t_s) / 86400.0)
    r = sat.at(t).position.m.T
    eph = load_ephemeris()
    s = (eph["sun"] - eph["earth"]).at(t).position.m.T
    s_hat = s / np.linalg.norm(s, axis=1, keepdims=True)
    along = np.sum(r * s_hat, axis=1)
    perp = np.linalg.norm(r - along[:, None] * s_hat, axis=1)
    return ~((along < 0) & (perp < 6378137.0))  # behind the Earth and inside its cylinder: umbra


def test_timeline_sunlit_fraction_is_at_the_rows_own_time():
    sc = load_scenario("scenarios/smoke.yaml")
    orbit = orbit_for(sc, 15)
    tl = pd.DataFrame(run_mission(sc, "oracle", orbits=15, orbit=orbit).timeline)
    t = tl["time_s"].to_numpy()
    now = _cylindrical_sunlit(sc, t)
    # away from the shadow's edges: the same state 15 s before and after (the penumbra takes ~9 s)
    clear = (now == _cylindrical_sunlit(sc, t - 15.0)) & (now == _cylindrical_sunlit(sc, t + 15.0))
    got = tl["sunlit_fraction"].to_numpy()
    assert clear.sum() > 0.95 * len(t)
    np.testing.assert_array_equal(got[clear] > 0.5, now[clear])
    assert np.all((got[clear] == 1.0) | (got[clear] == 0.0))  # full sun or umbra there
    # The test can tell a row stamped with its step's start (30 s earlier): those rows exist here.
    before = _cylindrical_sunlit(sc, t - 30.0)
    assert np.sum(clear & (before != now)) >= 5


def test_the_engine_flies_the_attitude_and_the_suns_distance():
    """Sun-pointing with a body-fixed array on the -z face: the array gets P_1AU nu (1 AU/r)^2, as a
    two-axis one does nadir-pointing, and the structure's Sun is that one face's bare area,
    alpha S (1 AU/r)^2 A_-z nu. Nadir-pointing with the same fixed array it gets cos(zenith angle) < 1."""
    import simpy

    from mission.engine.satellite import Satellite
    from mission.source.model import SourceModel

    base = load_scenario("scenarios/smoke.yaml")

    def satellite(**changes):
        sc = base.replace(**changes)
        orbit = orbit_for(sc, 1)
        return sc, orbit, Satellite(simpy.Environment(), sc, orbit, SourceModel.from_config(sc.source, sc.bench), 1, orbit.period_s)

    sc, orbit, sun = satellite(**{"orbit.attitude": "sun", "power.array.pointing": "fixed", "power.array.normal_body": [0, 0, -1]})
    _, _, tracking = satellite(**{"power.array.pointing": "two_axis"})
    _, _, fixed_nadir = satellite(**{"power.array.pointing": "fixed", "power.array.normal_body": [0, 0, -1]})
    nu, d = orbit.sunlit_fraction, orbit.sun_distance_factor
    p0 = sc.power.array_power_sunlit_W
    np.testing.assert_allclose(sun._generation_W, p0 * nu * d, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(tracking._generation_W, sun._generation_W, rtol=1e-12, atol=1e-9)
    lit = nu > 0.999
    assert np.max(np.array(fixed_nadir._generation_W)[lit] / (p0 * d[lit])) < 0.999
    st, env = sc.thermal.structure, sc.thermal.environment
    a_zenith = st.face_areas_m2[5]
    np.testing.assert_allclose(sun.loads.solar_W, st.absorptivity * env.solar_constant_W_per_m2 * d * a_zenith * nu, rtol=1e-12, atol=1e-9)
    assert 0.95 < d.mean() < 0.99  # late May: the Sun is 1.2 % farther than 1 AU
