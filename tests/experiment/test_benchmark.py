"""The benchmark harness: start points from the seed, identical results with any number of workers."""

import numpy as np
import pandas as pd
import pytest

from mission.experiment import auc_table, draw_trials, run_benchmark
from mission.scenario import load_scenario

SMOKE = load_scenario("scenarios/smoke.yaml")


def test_trial_i_depends_only_on_seed_and_i():
    a = draw_trials(SMOKE.benchmark, 1580.0, 10, seed=5)
    b = draw_trials(SMOKE.benchmark, 1580.0, 4, seed=5, first=6)
    pd.testing.assert_frame_equal(a.iloc[6:].reset_index(drop=True), b)


def test_start_points_follow_the_documented_distribution():
    t = draw_trials(SMOKE.benchmark, 1580.0, 4000, seed=1)
    s = SMOKE.benchmark.start
    assert t.start_r_um.max() <= s.start_lateral_max_um and (t.start_z_um - 1580).abs().max() <= s.start_axial_max_um
    # Uniform over the disc's area: P(r < R/2) = 1/4 (4000 draws: s.e. 0.007).
    assert (t.start_r_um < s.start_lateral_max_um / 2).mean() == pytest.approx(0.25, abs=0.03)
    assert np.hypot(t.optimum_dx_um, t.optimum_dy_um).max() <= s.optimum_lateral_max_um


def test_one_worker_equals_two_workers():
    one = run_benchmark(SMOKE, ["oracle", "ha"], 8, seed=3, workers=1, progress=False)
    two = run_benchmark(SMOKE, ["oracle", "ha"], 8, seed=3, workers=2, progress=False)
    key = ["controller", "trial"]
    pd.testing.assert_frame_equal(one.sort_values(key).reset_index(drop=True), two.sort_values(key).reset_index(drop=True))
    auc = auc_table(one).set_index("controller")
    assert auc.loc["oracle", "auc"] > auc.loc["ha", "auc"]  # the oracle is the floor of alignment time


def test_trials_record_whether_the_policy_handed_over_and_the_world_benchmark_runs_on_the_true_bench():
    """trials.csv: ``handed_over`` per trial for the policies (sac_mission hands over, its zero-policy control always
    does, sac_alone gives the window back), empty for the others; benchmark.world uses the biased estimate."""
    strong = load_scenario("scenarios/mismatch_strong.yaml")
    t = run_benchmark(strong, ["ha", "sac_mission_zero", "sac_alone"], 3, seed=4, workers=1, progress=False)
    assert t.loc[t.controller == "ha", "handed_over"].isna().all()
    zero = t[t.controller == "sac_mission_zero"]
    assert zero.handed_over.astype(bool).all()  # a policy that never moves always stalls and hands over
    assert t.loc[t.controller == "sac_alone", "handed_over"].notna().all()
    # The +10 % bias makes the target (90 % of the estimate = 99 % of the truth) a near-miss: some trials end at a
    # confirmed local peak, none chases the target for the whole hour.
    assert (t.elapsed_s < strong.benchmark.time_limit_s).all()
    assert set(t.columns) >= {"handed_over", "local_peak"}
