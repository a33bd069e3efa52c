"""The satellite's knowledge (issue 22, item 1): the on-board estimate, the local-peak rule, no truth but the oracle's."""

import dataclasses

import numpy as np
import pytest
import simpy

from mission.controllers.base import AlignTask, Controller, Measure
from mission.controllers.config import OnboardConfig
from mission.controllers.drive import run_trial, task_for
from mission.controllers.onboard import LocalPeakRule, OnboardEstimate
from mission.controllers.registry import CONTROLLER_NAMES, make_controller
from mission.engine.alignment import Recalibrator
from mission.engine.run import orbit_for, run_mission
from mission.engine.satellite import Satellite
from mission.scenario import load_scenario
from mission.source.model import SourceModel

LEO = load_scenario("scenarios/leo.yaml")


def _flat(_t):
    return 1.0


def test_estimate_starts_biased_and_scales_with_the_calibration():
    cfg = OnboardConfig(peak_rate_bias=0.10)
    crystal = SourceModel.from_config(LEO.source, LEO.bench).crystal
    est = OnboardEstimate.start(cfg, crystal.brightness_rel_scalar, 5e-6, 18676.0, 28.4, noise_counts=18000, noise_gate_s=30.0)
    assert est.max_rate_hz(28.4) == pytest.approx(1.1 * 18676.0)
    assert est.noise_rate_hz == pytest.approx(600.0) and est.noise_sigma_hz == pytest.approx(np.sqrt(18000) / 30)
    # Away from the peak temperature the signal (before dead time) scales by the calibration's brightness ratio.
    ratio = crystal.brightness_rel_scalar(29.4) / crystal.brightness_rel_scalar(28.4)
    g_inv = lambda m: m / (1 - m * 5e-6)  # noqa: E731
    n = g_inv(600.0)
    signal = g_inv(1.1 * 18676.0) - n
    expected = (signal * ratio + n) / (1 + (signal * ratio + n) * 5e-6)
    assert est.max_rate_hz(29.4) == pytest.approx(expected, rel=1e-12)
    assert ratio < 0.999  # the check above is not trivial


def test_estimate_updates_at_a_local_peak_and_rises_on_a_brighter_success():
    est = OnboardEstimate(_flat, 5e-6, 20000.0, 28.4, 600.0)
    assert est.confirm(19500.0, 28.4, local_peak=False) == ""  # a success below the estimate teaches nothing
    assert est.confirm(18300.0, 28.4, local_peak=True) == "local_peak"
    assert est.max_rate_hz(28.4) == 18300.0
    assert est.confirm(18700.0, 28.4, local_peak=False, counts=10_000) == ""  # +2.2 %: within 3 sigma of 1e4 counts
    assert est.confirm(18900.0, 28.4, local_peak=False, counts=10_000) == "raised"  # +3.3 %
    assert est.max_rate_hz(28.4) == 18900.0
    assert [u[0] for u in est.updates] == ["local_peak", "raised"]


def _bench():
    model = SourceModel.from_config(LEO.source, LEO.bench)
    bench = model.bench(28.4)
    return model, bench


class _Stay(Controller):
    """Counts at the peak for ever: it can never reach a target above the true peak."""

    name = "stay"

    def run(self, task, rng):
        while True:
            yield Measure(1.0)


def test_a_ten_percent_bias_is_recovered_in_one_alignment_by_the_local_peak_rule():
    """With the estimate 10 % high the mission's target (95 % of it = 104.5 % of the truth) is out of reach; the rule
    accepts the confirmed peak after stall_s, within one attempt, and the estimate lands within 1 % of the truth."""
    model, bench = _bench()
    truth = bench.max_rate_hz
    rule = LocalPeakRule.for_source(OnboardConfig(), model.coupling)
    assert rule is not None  # the default settings keep the rule on
    mission_rule = dataclasses.replace(LEO.benchmark, success_fraction=LEO.schedule.alignment_target)
    task = task_for(bench, mission_rule, 1.1 * truth, local_peak=rule, controller=_Stay())
    res = run_trial(_Stay(), bench, task, np.random.default_rng(1))
    assert res.aligned and res.local_peak and res.time_to_align_s is not None and res.confirmed_rate_hz is not None
    assert rule.stall_s <= res.time_to_align_s <= rule.stall_s + 120  # the stall, then the referee's checks
    est = OnboardEstimate(_flat, 5e-6, 1.1 * truth, 28.4, float(bench.detector.rate(0.0)))
    est.confirm(res.confirmed_rate_hz, 28.4, res.local_peak, res.confirmed_counts)
    assert est.max_rate_hz(28.4) == pytest.approx(truth, rel=0.01)  # 1e5 counts: 0.3 % shot noise
    # Without the rule the same controller chases the target until the time limit.
    res = run_trial(_Stay(), bench, dataclasses.replace(task, local_peak=None), np.random.default_rng(1))
    assert not res.aligned


@pytest.mark.parametrize("theta", [0.0, 0.785398, 2.0])
def test_the_local_peak_rule_refuses_a_point_off_the_peak(theta):
    """A controller that gives up 6 um off the peak (coupling 0.93), in any direction: a neighbour is better, not accepted."""
    model, bench = _bench()
    truth = bench.max_rate_hz
    bench.position = (6.0, theta, bench.z0_um)  # the optimum is on the axis
    assert 0.92 < bench.efficiency() < 0.94

    class GiveUp(Controller):
        name = "give_up"

        def run(self, task, rng):
            yield Measure(2.0)

    default_rule = LocalPeakRule.for_source(OnboardConfig(), model.coupling)
    assert default_rule is not None
    rule = dataclasses.replace(default_rule, floor_fraction=0.5)
    task = task_for(bench, LEO.benchmark, 1.2 * truth, local_peak=rule, controller=GiveUp())  # target out of reach
    res = run_trial(GiveUp(), bench, task, np.random.default_rng(2))
    assert not res.aligned and not res.local_peak
    bench.position = (0.5, 0.0, bench.z0_um)  # at the peak (the estimate 20 % high: no ordinary success): accepted
    res = run_trial(GiveUp(), bench, task_for(bench, LEO.benchmark, 1.2 * truth, local_peak=rule, controller=GiveUp()), np.random.default_rng(2))
    assert res.aligned and res.local_peak


class _GiveUp(Controller):
    name = "give_up"

    def run(self, task, rng):
        yield Measure(2.0)


def test_the_local_peak_rule_refuses_an_oblique_point_at_ninety_percent_and_leaves_the_fibre_at_the_best():
    """The hardest case for the neighbour test: off the peak laterally and axially at once (5.5 um and 340 um, the
    point that leo's mission accepted as a peak with 10^4 counts per neighbour): at 90 % of the peak its best
    neighbour is only ~4 % better. With the default 10^5 counts it is refused on every seed; with 10^4 it is not."""
    model, bench = _bench()
    truth = bench.max_rate_hz
    start = (5.5, -1.2, bench.z0_um + 340.0)
    bench.position = start
    assert 0.88 < bench.efficiency() / bench.peak_efficiency() < 0.92
    base = LocalPeakRule.for_source(OnboardConfig(), model.coupling)
    assert base is not None
    rule = dataclasses.replace(base, floor_fraction=0.5)
    weak = dataclasses.replace(rule, neighbour_counts=10_000)

    def accepted(r, seed):
        bench.position = start
        res = run_trial(_GiveUp(), bench, task_for(bench, LEO.benchmark, 1.2 * truth, local_peak=r, controller=_GiveUp()), np.random.default_rng(seed))
        assert bench.position == start  # refused or not, the fibre ends at the controller's best point
        return res.local_peak

    assert not any(accepted(rule, seed) for seed in range(12))
    assert any(accepted(weak, seed) for seed in range(12))  # the control: 10^4 counts let it through


@pytest.mark.parametrize("name", [n for n in CONTROLLER_NAMES])
def test_only_the_oracle_is_handed_the_truth(name):
    """By construction of the task: the mission's and the benchmark's tasks carry the optimum for the oracle alone,
    and the peak rate and the noise a controller is told are the on-board estimate and the shutter count, not the truth."""
    sc = LEO.replace(**{"onboard.peak_rate_bias": 0.1, "mission.orbits": 0.05})
    controller = make_controller(name, sc)
    env = simpy.Environment()
    orbit = orbit_for(sc, 0.05)
    sat = Satellite(env, sc, orbit, SourceModel.from_config(sc.source, sc.bench), 1, 0.05 * orbit.period_s)
    recal = Recalibrator(sat, controller, np.random.default_rng(0))
    task = recal._task()
    assert (task.truth is not None) == (name == "oracle")
    assert task.max_rate_hz == pytest.approx(1.1 * sat.true_max_rate_hz(), rel=1e-9)
    assert task.noise_rate_hz == recal.onboard.noise_rate_hz != float(sat.bench.detector.rate(0.0))
    bench_task = task_for(sat.bench, sc.benchmark, task.max_rate_hz, task.noise_rate_hz, controller=controller)
    assert (bench_task.truth is not None) == (name == "oracle")
    assert dataclasses.fields(AlignTask)  # the task's fields are all a controller can see


def test_leo_with_a_ten_percent_bias_keeps_aligning():
    """A short mission with the +10 % bias: the first recalibration ends at a local peak, the estimate is corrected,
    and every recalibration aligns (no controller chases the unreachable target)."""
    sc = LEO.replace(**{"onboard.peak_rate_bias": 0.10})
    res = run_mission(sc, "model", seed=3, orbits=8, timeline=False)
    recs = res.recalibrations
    assert recs and recs[0]["local_peak"] and recs[0]["estimate_update"] == "local_peak"
    assert recs[0]["estimate_after_hz"] == pytest.approx(recs[0]["true_max_rate_hz"], rel=0.02)
    assert all(r["aligned"] for r in recs)
