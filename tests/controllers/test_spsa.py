"""The SPSA baseline: Spall's gains, its steps, travel limits, and that it climbs the peak."""

import numpy as np
import pytest

from mission.controllers.base import Measure, MoveTo, Reading
from mission.controllers.config import SPSAConfig
from mission.controllers.drive import run_trial
from mission.controllers.spsa import SPSAController, gain_sequences
from mission.scenario import load_scenario
from mission.source.bench import Stage, cartesian
from mission.source.model import SourceModel
from tests.controllers.benches import make_bench, make_task


@pytest.fixture(scope="module")
def source():
    s = load_scenario("scenarios/leo.yaml")
    return SourceModel.from_config(s.source, s.bench)


_bench = make_bench
_task = make_task


def test_gain_sequences_are_spalls():
    cfg = SPSAConfig(a=3.0, c=0.7, stability_A=5.0)
    k = np.arange(6)
    a_k, c_k = gain_sequences(cfg, k)
    np.testing.assert_allclose(a_k, [3.0 / (kk + 1 + 5.0) ** 0.602 for kk in k], rtol=1e-14)
    np.testing.assert_allclose(c_k, [0.7 / (kk + 1) ** 0.101 for kk in k], rtol=1e-14)
    assert SPSAConfig().alpha == 0.602 and SPSAConfig().gamma == 0.101  # Spall's practical exponents


def _xyz(req_or_pos):
    if isinstance(req_or_pos, MoveTo):
        r, th, z = req_or_pos.r_um, req_or_pos.theta_rad, req_or_pos.z_um
    else:
        r, th, z = req_or_pos
    x, y = cartesian(r, th)
    return np.array([x, y, z])


def test_the_controller_steps_by_spalls_formula(source):
    """Drive the generator by hand with known counts: perturbations c_k Delta, step -a_k g_k."""
    cfg = SPSAConfig()
    bench = _bench(source, start=(10.0, 0.5, 1500.0))
    task = _task(bench)
    scale = np.array([cfg.lateral_scale_um, cfg.lateral_scale_um, cfg.axial_scale_um])
    gen = SPSAController(cfg).run(task, np.random.default_rng(1))
    counts = iter([4000, 3000, 2500, 2600])  # rate = counts / gate; the loss is -ln(rate - noise)
    req = next(gen)
    moves: list[np.ndarray] = []
    losses: list[float] = []
    while len(losses) < 4:
        if isinstance(req, MoveTo):
            pos = bench.stage.clip(req.r_um, req.theta_rad, req.z_um)
            moves.append(_xyz(pos))
            req = gen.send(pos)
        else:
            assert isinstance(req, Measure) and req.integration_s == cfg.gate_s
            n = next(counts)
            losses.append(-np.log(n / cfg.gate_s - task.noise_rate_hz))
            req = gen.send(Reading(n, cfg.gate_s, pos))
    moves.append(_xyz(req))
    theta = [(moves[0] + moves[1]) / 2, (moves[2] + moves[3]) / 2]
    x0, y0 = cartesian(*task.start[:2])
    np.testing.assert_allclose(theta[0], [x0, y0, task.z0_um], atol=1e-9)  # starts at (x, y, Z0)
    for k in (0, 1):
        a_k, c_k = gain_sequences(cfg, k)
        half = (moves[2 * k] - moves[2 * k + 1]) / 2 / scale
        np.testing.assert_allclose(np.abs(half), c_k, rtol=1e-12)  # +/- c_k along every axis
    delta = np.sign((moves[0] - moves[1]) / scale)
    a0, c0 = gain_sequences(cfg, 0)
    g = (losses[0] - losses[1]) / (2 * c0 * delta)
    np.testing.assert_allclose((theta[1] - theta[0]) / scale, -a0 * g, rtol=1e-9)


def test_travel_limits_hold(source):
    stage = Stage(r_max_um=25.0, z_min_um=1500.0, z_max_um=1620.0, speed_um_per_s=50.0, settle_s=0.5)
    bench = _bench(source, offset=(40.0, 0.0, 200.0), start=(24.0, 0.0, 1610.0), stage=stage)
    task = _task(bench, success_fraction=1.0, time_limit_s=300.0)  # the optimum is out of reach
    gen = SPSAController().run(task, np.random.default_rng(2))
    req = next(gen)
    requested = []
    for _ in range(400):
        if isinstance(req, MoveTo):
            requested.append((req.r_um, req.z_um))
            bench.move_to(req.r_um, req.theta_rad, req.z_um)
            req = gen.send(bench.position)
        else:
            n, dt = bench.measure(np.random.default_rng(len(requested)), req.integration_s)
            req = gen.send(Reading(n, dt, bench.position))
    r, z = np.array(requested).T
    assert np.all(r <= 25.0 + 1e-9) and np.all(z >= 1500.0 - 1e-9) and np.all(z <= 1620.0 + 1e-9)
    assert np.mean(r > 24.0) > 0.3  # pressed against the limit, towards the optimum


def test_improves_the_count_rate_from_a_moderate_misalignment(source):
    rng = np.random.default_rng(8)
    before: list[float] = []
    after: list[float] = []
    for seed in range(20):
        th = rng.uniform(-np.pi, np.pi)
        offset = (18.0 * np.cos(th), 18.0 * np.sin(th), rng.uniform(-300.0, 300.0))
        bench = _bench(source, offset, start=(8.0, rng.uniform(-np.pi, np.pi), source.coupling.optimum_z_um))
        before.append(bench.efficiency())
        task = _task(bench, success_fraction=1.0, time_limit_s=600.0)  # run on: the target is the peak
        res = run_trial(SPSAController(), bench, task, np.random.default_rng(seed))
        after.append(res.final_efficiency)
    before_eff, after_eff = np.array(before), np.array(after)
    assert np.mean(after_eff) > np.mean(before_eff) + 0.3
    assert np.mean(after_eff > before_eff) >= 0.8


def test_same_seed_same_trace(source):
    def trace(seed):
        bench = _bench(source, (12.0, -5.0, 150.0), (30.0, 2.0, 1100.0))
        return run_trial(SPSAController(), bench, _task(bench, success_fraction=1.0, time_limit_s=100.0), np.random.default_rng(seed), record_trace=True).trace

    a = trace(6)
    assert len(a) > 4 and a == trace(6)
    assert a != trace(7)
