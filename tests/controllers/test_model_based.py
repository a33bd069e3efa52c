"""The model-based controller: its likelihood fit, its probe design, and the controller on a bench."""

from typing import cast

import numpy as np
import pytest

from mission.controllers.base import AlignTask, Measure, MoveTo, Reading
from mission.controllers.config import ModelBasedConfig
from mission.controllers.drive import Episode, run_trial
from mission.controllers.model_based import ModelBasedController, spiral_points
from mission.scenario import load_scenario
from mission.source.model import SourceModel
from tests.controllers.benches import make_bench, make_task


@pytest.fixture(scope="module")
def scenario():
    return load_scenario("scenarios/leo.yaml")


@pytest.fixture(scope="module")
def source(scenario):
    return SourceModel.from_config(scenario.source, scenario.bench)


_bench = make_bench
_task = make_task


@pytest.fixture(scope="module")
def model(scenario, source):
    return ModelBasedController(ModelBasedConfig(), source).peak_model(_task(_bench(source)))


def test_peak_model_is_the_benchs_count_rate(source, model):
    bench = _bench(source, offset=(3.0, 4.0, 50.0))
    for r, th, z in [(10.0, 0.3, 1700.0), (25.0, -2.0, 900.0), (0.0, 0.0, 2600.0)]:
        x, y = r * np.cos(th), r * np.sin(th)
        expected = bench.expected_rate_hz((r, th, z))
        assert model.rate([[x, y, z]], (3.0, 4.0, bench.z0_um + 50.0, 0.0))[0] == pytest.approx(expected, rel=1e-9)
    # The analytic derivatives agree with finite differences.
    theta = np.array([3.0, 4.0, bench.z0_um + 50.0, 0.05])
    pts = np.array([[10.0, -5.0, 1500.0], [30.0, 2.0, 2200.0]])
    _, jac = model.rate_and_jacobian(pts, theta)
    for i, h in enumerate([1e-4, 1e-4, 1e-2, 1e-7]):
        e = np.zeros(4)
        e[i] = h
        fd = (model.rate(pts, theta + e) - model.rate(pts, theta - e)) / (2 * h)
        np.testing.assert_allclose(jac[:, i], fd, rtol=1e-4)


def test_mle_recovers_the_peak_within_its_cramer_rao_bound(source, model):
    """Synthetic Poisson counts, not the controller: the fit's error matches the Fisher bound."""
    z0 = source.coupling.optimum_z_um
    truth = np.array([7.3, -4.1, z0 + 120.0, 0.0])
    r_star, d_star = model.design_radius_um(), model.axial_design_um(50.0, 0.5)
    guess = truth[:3] + np.array([4.0, -3.0, 0.0])  # the design sits around a wrong estimate
    phi = np.arange(3) * 2 * np.pi / 3
    design = [tuple(guess)] + [(guess[0] + r_star * np.cos(p), guess[1] + r_star * np.sin(p), guess[2]) for p in phi]
    design += [(guess[0], guess[1], guess[2] + d_star), (guess[0], guess[1], guess[2] - d_star)]
    pts = np.array(design)
    gates = np.array([0.02, 0.1, 0.1, 0.1, 1.0, 1.0])
    crb = np.sqrt(np.diag(np.linalg.inv(model.fisher(pts, gates, truth))))
    # One flank probe of 0.1 s pins the lateral position to ~0.4 um; three do better than 0.5 um,
    # far inside the ~7 um that the 90 % criterion allows; two 1 s axial probes give z0 to ~20 um.
    assert crb[0] < 0.5 and crb[1] < 0.5 and 5.0 < crb[2] < 50.0
    rng = np.random.default_rng(11)
    mean_rate = model.rate(pts, truth)
    flat = [1e6, 1e6, 1e6, 1e6]  # priors this wide leave the maximum-likelihood estimate
    fits = []
    for _ in range(40):
        counts = rng.poisson(mean_rate * gates)
        starts = [np.r_[guess, 0.0], np.r_[guess[:2], guess[2] + 400.0, 0.0], np.r_[guess[:2], guess[2] - 400.0, 0.0]]
        theta, _ = model.fit(pts, counts, gates, starts, np.r_[guess, 0.0], flat)
        fits.append(theta - truth)
    errors = np.array(fits)
    # Every fit within 4 sigma of the bound (a 6e-5 chance per coordinate for an efficient estimator) ...
    assert np.all(np.abs(errors[:, :3]) < 4 * crb[:3])
    # ... and the spread is the bound's: 40 samples give the rms to ~11 %, so 0.65-1.5 is > 3 SE.
    rms = np.sqrt(np.mean(errors[:, :3] ** 2, axis=0))
    assert np.all(rms > 0.65 * crb[:3]) and np.all(rms < 1.5 * crb[:3])


def test_flank_probes_carry_more_information_than_the_top(model):
    theta = (0.0, 0.0, 1580.0, 0.0)

    def lateral_info(radius):
        phi = np.arange(3) * 2 * np.pi / 3 + 0.3
        pts = [(radius * np.cos(p), radius * np.sin(p), 1580.0) for p in phi]
        f = model.fisher(pts, np.full(3, 0.1), theta)
        return float(np.min(np.linalg.eigvalsh(f[:2, :2])))  # the worst-determined lateral direction

    r_star = model.design_radius_um()
    # For eta = exp(-r^2/w^2) the radial information ~ r^2 eta peaks at r = w (= the 1/e^2 radius
    # / sqrt 2); noise and dead time move it by a few per cent.
    assert r_star == pytest.approx(model.waist1_um, rel=0.05)
    assert r_star == pytest.approx(model.lateral_radius_um / np.sqrt(2), rel=0.05)
    flank, top = lateral_info(r_star), lateral_info(0.0)
    assert top < 1e-9 * flank  # on the top the counts do not change with the peak's position
    assert flank > 5 * lateral_info(0.2 * r_star)  # ~ r^2 near the top
    assert flank > lateral_info(0.7 * r_star) and flank > lateral_info(1.4 * r_star) and flank > 5 * lateral_info(2.5 * r_star)


def test_spiral_starts_on_axis_and_keeps_its_spacing():
    pts = spiral_points(30.0, 200.0)
    assert pts[0] == (0.0, 0.0)
    r = np.hypot(*np.array(pts).T)
    assert np.all(np.diff(r) >= -1e-9) and r.max() <= 200.0
    assert len(pts) == len(set(pts)) and len(pts) > np.pi * (200 / 30) ** 2 * 0.8


class _NoTruth:
    """An AlignTask whose ``truth`` cannot be read."""

    def __init__(self, task):
        self._task = task

    def __getattr__(self, name):
        if name == "truth":
            raise AssertionError("the controller read task.truth")
        return getattr(self._task, name)


def test_aligns_from_moderate_misalignments_without_the_truth(scenario, source):
    ctrl = ModelBasedController(ModelBasedConfig(), source)
    rng = np.random.default_rng(5)
    times: list[float] = []
    for seed in range(20):
        r, th = 20.0 * np.sqrt(rng.random()), rng.uniform(-np.pi, np.pi)
        offset = (r * np.cos(th), r * np.sin(th), rng.uniform(-300.0, 300.0))
        start = (40.0 * np.sqrt(rng.random()), rng.uniform(-np.pi, np.pi), source.coupling.optimum_z_um + rng.uniform(-500, 500))
        bench = _bench(source, offset, start)
        task = _task(bench)
        # (a proxy that raises on .truth stands in for the task: duck-typed, hence the cast)
        res = run_trial(ctrl, bench, cast(AlignTask, _NoTruth(task)) if seed == 0 else task, np.random.default_rng(seed))
        times.append(res.time_to_align_s if res.aligned and res.time_to_align_s is not None else np.inf)
        if res.aligned:  # (the 300-count check can pass at 0.85 of the peak by a 1-sigma fluctuation)
            assert res.final_efficiency > 0.8
    took = np.array(times)
    assert np.mean(np.isfinite(took)) >= 0.9
    # The axial move to the optimum alone takes up to ~16 s at 50 um/s; the probes add a few s.
    assert np.median(took) < 30.0


def test_coarse_search_finds_a_peak_far_off_axis(scenario, source):
    bench = _bench(source, offset=(90.0, -60.0, 0.0), start=(250.0, 1.0, source.coupling.optimum_z_um + 300.0))
    res = run_trial(ModelBasedController(ModelBasedConfig(), source), bench, _task(bench), np.random.default_rng(3))
    assert res.aligned and res.time_to_align_s is not None and res.time_to_align_s < 300.0 and res.measurements > 20


def test_same_seed_same_trace(scenario, source):
    ctrl = ModelBasedController(ModelBasedConfig(), source)

    def trace(seed):
        bench = _bench(source, (12.0, -5.0, 150.0), (30.0, 2.0, 1100.0))
        return run_trial(ctrl, bench, _task(bench), np.random.default_rng(seed), record_trace=True).trace

    assert trace(4) == trace(4)
    assert trace(4) != trace(5)


def test_first_a_count_then_without_signal_the_search_starts_on_axis_at_z0(scenario, source):
    bench = _bench(source, start=(30.0, 0.0, 400.0))
    gen = ModelBasedController(ModelBasedConfig(), source).run(_task(bench), np.random.default_rng(0))
    first = next(gen)
    assert isinstance(first, Measure)
    req = gen.send(Reading(int(bench.detector.rate(0.0) * first.integration_s), first.integration_s, bench.position))
    assert isinstance(req, MoveTo)  # no signal: the coarse search moves
    assert req.z_um == pytest.approx(source.coupling.optimum_z_um) and req.r_um == 0.0


def test_readings_handed_over_enter_the_fit(source):
    # sac_mission's fallback hands the model the readings its policy took. From ~100 um off the peak (noise
    # only) the model alone must search its spiral from the axis out to the peak 130 um off axis; with three earlier readings on the peak's flanks in its
    # likelihood it goes straight to the peak.
    bench = make_bench(source, offset=(100.0, -80.0, 150.0))
    z = bench.z0_um + 150.0
    rng = np.random.default_rng(2)
    history = []
    for x, y in [(108.0, -80.0), (100.0, -72.0), (92.0, -83.0)]:
        bench.position = bench.stage.clip(float(np.hypot(x, y)), float(np.arctan2(y, x)), z)
        counts, dt = bench.measure(rng, 1.0)
        history.append(Reading(int(counts), dt, bench.position))
    start = (60.0, 2.0, z)  # (-25, 55): ~190 um from the peak

    class Helped(ModelBasedController):
        """Handed ``hist`` as another controller's readings (as sac_mission hands over)."""

        def __init__(self, hist):
            super().__init__(source=source)
            self.hist = hist

        def run(self, task, rng, history=()):
            return super().run(task, rng, history=self.hist)

    def attempt(hist):
        ctrl = Helped(hist)
        bench.position = bench.stage.clip(*start)
        return run_trial(ctrl, bench, make_task(bench, success_min_counts=10_000), np.random.default_rng(3))

    alone, helped = attempt(()), attempt(history)
    assert alone.aligned and helped.aligned
    assert helped.measurements <= 12 < alone.measurements


def test_fit_reaches_the_map_that_slsqp_reaches(source, model):
    """Projected Fisher scoring against a general-purpose optimiser (scipy's SLSQP) on the same posterior.

    Random probe sets (3-40 points, some past the plain-float limit of 16), random truths, gates
    and priors, bounds that sometimes hold the amplitude: the scoring's -log posterior is never
    worse than SLSQP's by more than 1e-6 (SLSQP's own stopping tolerance), from the same start.
    """
    from scipy.optimize import minimize

    z0 = source.coupling.optimum_z_um
    rng = np.random.default_rng(3)
    worse = []
    for _ in range(60):
        truth = np.array([rng.normal(0, 6), rng.normal(0, 6), z0 + rng.normal(0, 200), rng.normal(0, 0.1)])
        n = int(rng.integers(3, 41))
        pts = np.column_stack([truth[0] + rng.normal(0, 8, n), truth[1] + rng.normal(0, 8, n), truth[2] + rng.normal(0, 300, n)])
        gates = rng.uniform(0.01, 2.0, n)
        counts = rng.poisson(model.rate(pts, truth) * gates)
        mean = np.array([0.0, 0.0, z0, 0.0])
        sig = np.array([30.0, 30.0, 300.0, rng.choice([0.05, 0.3])])
        bounds = [(-200, 200), (-200, 200), (z0 - 3000, z0 + 3000), (-3.0, rng.choice([0.0, 1.0]))]
        start = mean + np.array([rng.normal(0, 5), rng.normal(0, 5), rng.normal(0, 100), 0.0])
        _, ours = model.fit(pts, counts, gates, [start], mean, sig, bounds)

        def posterior(th):
            m = model.rate(pts, th)
            z = (th - mean) / sig
            return float(np.sum(gates * m - counts * np.log(gates * m)) + 0.5 * z @ z)

        scale = np.array([1.0, 1.0, 0.1 * model.rayleigh_um, 0.05])
        ref = minimize(lambda u: posterior(u * scale), start / scale, method="SLSQP", bounds=[(lo / s, hi / s) for (lo, hi), s in zip(bounds, scale)])
        worse.append(ours - ref.fun)
    assert max(worse) < 1e-6, f"scoring ended above SLSQP's optimum by up to {max(worse):.3g}"


def test_a_knock_during_the_attempt_does_not_hold_the_fit_for_the_hour(source):
    # vibration_heavy, seed 0: a wheel desaturation moved the peak 13 um laterally 30 s into an attempt; the
    # fit, settled on the readings from before, blamed z and probed the axial flanks for the rest of the hour.
    # After _RESTART_AXIAL_ROUNDS such rounds it now forgets the old readings and starts afresh where it is.
    from mission.controllers.model_based import _RESTART_AXIAL_ROUNDS

    bench = make_bench(source, offset=(-62.5, 41.2, 450.0), start=(60.9, 2.63, source.coupling.optimum_z_um))
    task = make_task(bench, success_fraction=0.95, success_min_counts=10_000)
    episode = Episode(ModelBasedController(source=source), bench, task, np.random.default_rng(0))
    while episode.result.measurements < 4 and not episode.done:  # the first check and a round of flank probes
        episode.step()
    assert not episode.done, "still working when the knock comes"
    bench.optimum_offset_um = (-75.9, 43.5, 150.0)  # the knock
    while not episode.done:
        episode.step()
    assert _RESTART_AXIAL_ROUNDS >= 3  # a few axial rounds first: a defocused peak is what they are for
    assert episode.result.aligned and episode.result.time_to_align_s < 900.0
