"""The oracle's lower bound: the success region, the nearest point of it, and no controller below it."""

import dataclasses
import math

import numpy as np
import pytest

from mission.controllers.drive import run_trial, task_for
from mission.controllers.oracle import Oracle, alignment_bound, success_coupling
from mission.experiment import run_benchmark
from mission.scenario import load_scenario
from mission.source.bench import cartesian
from mission.source.model import SourceModel

_SCENARIO = load_scenario("scenarios/leo.yaml")
_MODEL = SourceModel.from_config(_SCENARIO.source, _SCENARIO.bench)


def _bench(offset=(0.0, 0.0, 0.0), start=(0.0, 0.0, None)):
    bench = _MODEL.bench(_MODEL.benchmark_temperature_C(_SCENARIO.benchmark))
    bench.optimum_offset_um = offset
    r, th, z = start
    bench.position = bench.stage.clip(r, th, bench.z0_um if z is None else z)
    return bench, task_for(bench, _SCENARIO.benchmark)


def test_the_success_rule_on_the_measured_rate_needs_88_75_percent_coupling():
    # By hand (Knoll eq. 4.26, m = R / (1 + R tau), tau = 5 us): the peak's true rate is
    # 0.2 mW x 1e6 /s/mW x 0.10 + 600 = 20 600 /s, registered 20 600 / 1.103 = 18 676 /s;
    # 90 % of it, 16 809 /s, is registered from a true 16 809 / (1 - 16 809 x 5e-6) = 18 351 /s,
    # i.e. 17 751 /s of signal: 0.8875 of the peak's 20 000 /s.
    bench, task = _bench()
    assert bench.max_rate_hz == pytest.approx(20_600 / 1.103, rel=1e-6)
    assert success_coupling(bench, task) == pytest.approx(0.88755, abs=5e-5)
    # Without dead time it would be 0.9 (the rule is linear in the rate then, up to the noise share).
    no_dead = dataclasses.replace(bench.detector, dead_time_s=0.0)
    bench.detector = no_dead
    assert success_coupling(bench, dataclasses.replace(task, max_rate_hz=bench.max_rate_hz)) == pytest.approx((0.9 * 20_600 - 600) / 20_000, abs=1e-9)


def test_the_margin_lowers_the_region_by_sigma_over_root_n():
    bench, task = _bench()
    # 5 sigma over 10 000 counts: 5 % of the target rate.
    m = bench.detector.rate(bench.source_rate_hz * success_coupling(bench, task, sigma=5.0))
    assert m == pytest.approx(0.95 * task.target_rate_hz, rel=1e-9)


def test_the_bound_of_a_purely_axial_start_is_the_travel_to_the_regions_edge():
    # On axis, the coupling of two matched Gaussian modes is 1 / (1 + (d / 2 z_R)^2)
    # (Joyce & DeLoach 1984): the region's edge lies 2 z_R sqrt(1/eta - 1) from the optimum.
    bench, task = _bench(offset=(0.0, 0.0, 0.0), start=(0.0, 0.0, 1580.0 + 1500.0))
    eta = success_coupling(bench, task, sigma=5.0)
    w = bench.coupling.waists_um[0]
    z_r = math.pi * w**2 / 1.55
    edge = 2 * z_r * math.sqrt(1 / eta - 1)
    b = alignment_bound(bench, task)
    travel = (bench.position[2] - bench.z0_um - edge) / bench.stage.speed_um_per_s + bench.stage.settle_s
    assert b.move_s == pytest.approx(travel, abs=1e-3)  # 0.05 um of stage travel
    assert b.read_s == pytest.approx(10_000 / (bench.max_rate_hz * 1.05))
    assert b.coupling == pytest.approx(eta, rel=1e-6)


def test_a_start_inside_the_region_costs_only_the_reading():
    bench, task = _bench(offset=(3.0, 0.0, 100.0))
    b = alignment_bound(bench, task)
    assert b.move_s == 0.0 and b.time_s == pytest.approx(b.read_s)


def test_no_point_of_the_region_is_nearer_than_the_bounds_point():
    # Brute force: sample the stage around the start; every sampled point of the region must
    # be at least as far (largest-axis travel) as the point the bound found, which lies in it.
    rng = np.random.default_rng(8)
    for _ in range(6):
        off = (rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-300, 300))
        start = (rng.uniform(10, 40), rng.uniform(-np.pi, np.pi), 1580.0 + rng.uniform(-1000, 1000))
        bench, task = _bench(off, start)
        b = alignment_bound(bench, task)
        x0, y0 = cartesian(start[0], start[1])
        d_best = b.distance_um
        assert b.move_s == pytest.approx(bench.stage.travel_time_s(bench.position, b.position), abs=1e-9)
        bx, by = cartesian(b.position[0], b.position[1])
        assert max(abs(bx - x0), abs(by - y0), abs(b.position[2] - bench.position[2])) == pytest.approx(d_best, abs=1e-3)
        assert b.coupling >= b.threshold_coupling - 1e-6
        pts = np.column_stack([x0 + rng.uniform(-60, 60, 200_000), y0 + rng.uniform(-60, 60, 200_000), bench.position[2] + rng.uniform(-1500, 1500, 200_000)])
        eta = bench.coupling.efficiency(pts[:, 0] - off[0], pts[:, 1] - off[1], pts[:, 2] - off[2])
        inside = pts[eta >= b.threshold_coupling * bench.coupling.peak_efficiency]
        cheb = np.max(np.abs(inside - [x0, y0, bench.position[2]]), axis=1)
        assert cheb.min() >= d_best - 1e-6


def test_the_oracle_trial_is_the_bound_and_the_running_oracle_is_slower():
    from mission.controllers.drive import Episode

    bench, task = _bench(offset=(10.0, -5.0, 200.0), start=(40.0, 1.0, 1000.0))
    b = alignment_bound(bench, task)
    res = run_trial(Oracle(), bench, task, np.random.default_rng(0))
    assert res.aligned and res.time_to_align_s == pytest.approx(b.time_s)
    bench, task = _bench(offset=(10.0, -5.0, 200.0), start=(40.0, 1.0, 1000.0))
    episode = Episode(Oracle(), bench, task, np.random.default_rng(0))
    while not episode.done:
        episode.step()
    done = episode.result
    assert done.aligned and done.time_to_align_s is not None and done.time_to_align_s > b.time_s


@pytest.mark.parametrize("case", ["drifting", "fixed"])
def test_no_controller_beats_the_bound_on_any_trial(case):
    # 60 start points of the benchmark (the fixed-source case: the paper's, optimum at Z0), every
    # controller. benchmarks/alignment.py checks the same on 500 trials.
    scenario = _SCENARIO
    if case == "fixed":
        start = dataclasses.replace(scenario.benchmark.start, optimum_lateral_max_um=0.0, optimum_axial_max_um=0.0)
        scenario = dataclasses.replace(scenario, benchmark=dataclasses.replace(scenario.benchmark, start=start))
    table = run_benchmark(scenario, ["oracle", "ha", "sac", "model", "spsa"], 60, seed=11, progress=False)
    t = table.pivot(index="trial", columns="controller", values="time_to_align_s")
    assert t["oracle"].notna().all() and (t["oracle"] > 0).all()
    for name in ("ha", "sac", "model", "spsa"):
        margin = (t[name] - t["oracle"]).dropna()
        assert len(margin) >= 50 and (margin > 0).all(), (name, margin.min())
