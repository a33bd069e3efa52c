"""The key per pass: which station makes key when (single vs dual downlink), and the tables that carry it."""

import numpy as np
import pandas as pd
import pytest

from mission.engine.run import orbit_for
from mission.reporting.key import key_per_day, key_table
from mission.reporting.passes import merge_intervals, pass_frame
from mission.scenario import load_scenario

from ..conftest import ROOT

SMOKE = ROOT / "scenarios" / "smoke.yaml"
ORBITS = 15.0  # a day: the first passes are in daylight at the stations, the later ones at night
RATE = {"c": (np.array([0.0]), np.array([2e5]))}  # a constant 2e5 pairs/s, held from t = 0


@pytest.fixture(scope="module")
def smoke_orbit():
    sc = load_scenario(SMOKE)
    orbit = orbit_for(sc, ORBITS)
    return sc, orbit, ORBITS * orbit.period_s


def _overlap_s(a: tuple[float, float], spans: list[tuple[float, float]]) -> float:
    return sum(max(0.0, min(a[1], b[1]) - max(a[0], b[0])) for b in spans)


def test_dual_downlink_needs_both_stations_in_view(smoke_orbit):
    sc, orbit, duration = smoke_orbit
    dual = sc.replace(**{"link.mode": "dual", "link.dual_stations": ["Delingha", "Nanshan"]})
    passes = pass_frame(dual, orbit, duration)
    table = key_table(dual, orbit, passes, RATE)
    nanshan = [(a, b) for s, a, b in zip(passes.station, passes.rise_s, passes.set_s, strict=True) if s == "Nanshan"]
    step = dual.link.qkd.sample_s
    keyed = 0
    for i, p in passes.iterrows():
        row = table.loc[i]
        if p.station == "Delingha":
            both = _overlap_s((p.rise_s, p.set_s), nanshan)
            assert row.keyed_s <= both + step  # the block is the time both see the satellite (to a sample)
            if both == 0.0:
                assert row.keyed_s == 0.0 and row.secure_bits_c == 0.0 and row.coincidences_c == 0.0
            else:
                keyed += 1
                assert row.partner == "Nanshan"
                assert row.partner_loss_mean_dB > 0
        else:  # the partner's and the other stations' passes book no key
            assert np.isnan(row.secure_bits_c) and row.keyed_s == 0.0
    assert keyed > 0, "the smoke orbit should have a pass seen from both stations"


def test_single_downlink_serves_one_station_at_a_time(smoke_orbit):
    sc, orbit, duration = smoke_orbit
    passes = pass_frame(sc, orbit, duration)
    table = key_table(sc, orbit, passes, RATE)
    union = sum(b - a for a, b in merge_intervals(list(zip(passes.rise_s, passes.set_s, strict=True))))
    # every second in view is keyed once: the union of the passes, to a sample per pass
    assert table.keyed_s.sum() == pytest.approx(union, abs=sc.link.qkd.sample_s * len(passes))
    assert table.keyed_s.sum() < passes.duration_s.sum() or union == passes.duration_s.sum()
    night = table[table.keyed_s > 0]
    # the link loss at culmination is the pass's best (highest elevation, shortest range), below the mean
    assert (table.arm_loss_culmination_dB <= table.arm_loss_mean_dB + 1e-9).all()
    assert ((night.qber_c >= sc.link.qkd.intrinsic_qber) & (night.qber_c <= 0.5)).all()
    assert (night.secure_bits_c <= night.secure_bits_asymptotic_c + 1e-9).all()


def test_key_is_deterministic_and_grows_with_the_pair_rate(smoke_orbit):
    sc, orbit, duration = smoke_orbit
    passes = pass_frame(sc, orbit, duration)
    a = key_table(sc, orbit, passes, RATE)
    b = key_table(sc, orbit, passes, RATE)
    pd.testing.assert_frame_equal(a, b)
    brighter = key_table(sc, orbit, passes, {"c": (np.array([0.0]), np.array([4e5]))})
    assert key_per_day(brighter, "c", duration) > key_per_day(a, "c", duration) > 0


def test_the_api_and_the_summary_carry_the_key():
    import mission

    res = mission.simulate(SMOKE, controllers=["ha"], orbits=2)
    for col in ("arm_loss_culmination_dB", "arm_loss_mean_dB", "coincidences_ha", "qber_ha", "sifted_bits_ha", "secure_bits_asymptotic_ha", "secure_bits_ha"):
        assert col in res.passes, col
    assert len(res.passes) > 0 and (res.passes.arm_loss_culmination_dB > 10).all()  # a LEO downlink loses > 10 dB
    from mission.engine import orbit_period_s

    day = float(res.summary.secure_bits_per_day.iloc[0])
    duration = 2 * orbit_period_s(load_scenario(SMOKE).orbit)
    assert day == pytest.approx(res.passes.secure_bits_ha.sum() * 86400 / duration, rel=1e-9)


def test_the_report_reads_each_runs_own_key_table(smoke_orbit):
    # The pass table's key columns come from the runs (each run's summary made them): the same frame
    # as computing every block again for all controllers together, and the summary is their sum.
    import dataclasses

    from mission.engine.run import run_mission
    from mission.reporting.key import pass_table_with_key
    from mission.reporting.mission_page import mission_frames

    sc, orbit, duration = smoke_orbit
    results = [run_mission(sc, name, sc.seed, ORBITS, orbit) for name in ("ha", "oracle")]
    timeline = mission_frames(results)[2]
    reused = pass_table_with_key(sc, orbit, timeline, results, duration)
    bare = [dataclasses.replace(r, pass_key=None) for r in results]
    computed = pass_table_with_key(sc, orbit, timeline, bare, duration)
    pd.testing.assert_frame_equal(reused, computed)
    assert reused.secure_bits_oracle.sum() > 0
    for r in results:
        assert r.summary["secure_bits"] == pytest.approx(float(np.nansum(reused[f"secure_bits_{r.controller}"])), rel=1e-12)
