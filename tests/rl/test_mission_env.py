"""mission/FiberAlignMission-v0: a valid gymnasium env whose curriculum starts at the benchmark's distribution."""

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import mission.rl  # noqa: E402,F401
from mission.experiment.trials import draw_start  # noqa: E402
from mission.rl.mission_env import draw_mission_start  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402

LEO = load_scenario("scenarios/leo.yaml")


def test_check_env_passes_without_warnings():
    from gymnasium.utils.env_checker import check_env

    env = gym.make("mission/FiberAlignMission-v0", scenario=LEO).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)


def test_difficulty_zero_is_the_benchmark_and_one_widens_it():
    z0 = 1580.0
    for seed in range(20):
        a = draw_start(LEO.benchmark.start, z0, np.random.default_rng(seed))
        start, offset, rate = draw_mission_start(LEO, 0.0, z0, np.random.default_rng(seed))
        assert np.allclose(start, a[0]) and np.allclose(offset, a[1]) and rate == 1.0
    wide = [draw_mission_start(LEO, 1.0, z0, np.random.default_rng(s)) for s in range(400)]
    dz = np.array([w[1][2] for w in wide])
    rates = np.array([w[2] for w in wide])
    cfg = LEO.controllers.sac_mission
    # The optimum now ranges over the benchmark's +/-300 um plus the common shift, and the source dims.
    assert np.abs(dz).max() > LEO.benchmark.start.optimum_axial_max_um + 0.5 * cfg.train_shift_axial_max_um
    assert rates.min() < 0.6 and rates.max() <= 1.0


def test_episode_truncates_at_a_stall():
    env = gym.make("mission/FiberAlignMission-v0", scenario=LEO)
    env.reset(seed=1, options={"difficulty": 0.0})
    env.unwrapped.bench.optimum_offset_um = (200.0, 0.0, 0.0)  # far beyond any signal: no progress possible
    steps = 0
    while steps < 100:
        _, _, terminated, truncated, info = env.step(np.zeros(3, dtype=np.float32))
        steps += 1
        if terminated or truncated:
            break
    assert truncated and info["stalled"] and steps == LEO.controllers.sac_mission.stall_steps


def test_kicks_follow_the_scenarios_own_events():
    """train_kicks: events draws each kind as often as it happens (events per day), with its own sigmas."""
    from mission.orbit.elements import orbit_period_estimate_s
    from mission.rl.mission_env import KickModel

    kicks = KickModel.of(LEO)
    exits_per_day = 86400.0 / orbit_period_estimate_s(LEO.orbit)
    per_day = [e.rate_per_day if e.trigger == "poisson" else e.probability * exits_per_day for e in LEO.disturbances.events]
    assert np.allclose(kicks.weights, np.array(per_day) / sum(per_day))
    draws = np.array([kicks.draw(np.random.default_rng(s)) for s in range(4000)])
    # A mixture of zero-mean normals: its variance per axis is the weighted mean of the kinds' variances.
    expected = np.sqrt(kicks.weights @ kicks.sigmas_um ** 2)
    assert np.allclose(draws.std(axis=0), expected, rtol=0.08)
    fixed = KickModel.of(LEO.replace(**{"controllers.sac_mission.train_kicks": "fixed"}))
    cfg = LEO.controllers.sac_mission
    assert np.allclose(fixed.sigmas_um, [[cfg.train_kick_lateral_sigma_um] * 2 + [cfg.train_kick_axial_sigma_um]])

