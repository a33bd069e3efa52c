"""mission/FiberAlignMission-v0: a valid gymnasium env whose curriculum starts at the benchmark's distribution."""

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import mission.rl  # noqa: E402,F401
from mission.experiment.trials import draw_start  # noqa: E402
from mission.rl.mission_env import KickModel, draw_mission_start  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402
from mission.source.model import SourceModel  # noqa: E402

LEO = load_scenario("scenarios/leo.yaml")
LEO_STAGE = SourceModel.from_config(LEO.source, LEO.bench).stage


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
    from mission.orbit.config import orbit_period_estimate_s
    from mission.rl.mission_env import KickModel

    kicks = KickModel.of(LEO)
    exits_per_day = 86400.0 / orbit_period_estimate_s(LEO.orbit)
    per_day = [e.rate_per_day if e.trigger == "poisson" else e.probability * exits_per_day for e in LEO.disturbances.events]
    assert np.allclose(kicks.weights, np.array(per_day) / sum(per_day))
    draws = np.array([kicks.draw(np.random.default_rng(s)) for s in range(4000)])
    # A mixture of zero-mean normals: its variance per axis is the weighted mean of the kinds' variances.
    expected = np.sqrt(kicks.weights @ kicks.sigmas_um**2)
    assert np.allclose(draws.std(axis=0), expected, rtol=0.08)
    fixed = KickModel.of(LEO.replace(**{"controllers.sac_mission.train_kicks": "fixed"}))
    cfg = LEO.controllers.sac_mission
    assert np.allclose(fixed.sigmas_um, [[cfg.train_kick_lateral_sigma_um] * 2 + [cfg.train_kick_axial_sigma_um]])


def test_training_episodes_end_at_their_own_target():
    # An episode at the optimum with a 0.95 training target still ends at once (~0.99 c_max measured),
    # and one 6 um off axis (coupling ~0.925) ends under the 0.9 rule but not under 0.95.
    import dataclasses

    def first_step(fraction, offset_um):
        cfg = dataclasses.replace(LEO.controllers.sac_mission, train_success_fraction=fraction)
        sc = dataclasses.replace(LEO, controllers=dataclasses.replace(LEO.controllers, sac_mission=cfg))
        env = gym.make("mission/FiberAlignMission-v0", scenario=sc).unwrapped
        env.reset(seed=3, options={"difficulty": 0.0})
        env.bench.optimum_offset_um = (0.0, 0.0, 0.0)
        env.bench.position = (offset_um, 0.0, env.bench.z0_um)
        return env.step(np.zeros(3, dtype=np.float32))[2]

    assert first_step(0.9, 6.0) and not first_step(0.95, 6.0) and first_step(0.95, 0.0)


def test_peak_bonus_counts_e_folds_of_the_shortfall_from_c_max():
    import dataclasses
    import math

    from mission.controllers.mission_mdp import MissionObservation, mission_reward

    cfg = dataclasses.replace(LEO.controllers.sac_mission, peak_bonus=0.5)
    base = dataclasses.replace(cfg, peak_bonus=0.0)
    obs = MissionObservation(cfg, max_rate_hz=2.0e4, noise_rate_hz=600.0, stage=LEO_STAGE)
    obs.reset((0.0, 0.0, 1500.0), 1.8e4)  # best so far: 0.90 c_max
    extra = lambda rate, best: mission_reward(cfg, obs, rate, best, best) - mission_reward(base, obs, rate, best, best)  # noqa: E731
    # 0.90 -> 0.95: the shortfall halves, one e-fold's ln 2.
    assert extra(1.9e4, 1.8e4) == pytest.approx(0.5 * math.log(2.0))
    assert extra(1.7e4, 1.8e4) == 0.0  # worse than the best: nothing
    # Above the floor (1 % of c_max) nothing more is paid: a lucky reading over c_max is worth 0.99 c_max.
    assert extra(2.1e4, 1.8e4) == pytest.approx(0.5 * math.log(0.1 / 0.01))


def test_limit_starts_put_the_optimum_within_one_step_of_a_travel_limit():
    from mission.rl.mission_env import draw_limit_start

    cfg, stage = LEO.controllers.sac_mission, LEO_STAGE
    z0 = 2000.0
    kinds = set()
    for seed in range(300):
        rng = np.random.default_rng(seed)
        _, (ox, oy, oz) = draw_limit_start(stage, cfg, z0, rng, KickModel.of(LEO))
        r, z = float(np.hypot(ox, oy)), z0 + oz
        near = [stage.r_max_um - r <= cfg.xy_step_max_um + 1e-9, z - stage.z_min_um <= cfg.z_step_max_um + 1e-9, stage.z_max_um - z <= cfg.z_step_max_um + 1e-9]
        assert any(near) and r <= stage.r_max_um and stage.z_min_um <= z <= stage.z_max_um  # reachable, by a limit
        kinds.add(near.index(True))
    assert kinds == {0, 1, 2}  # all three limits


def test_domain_randomisation_hides_the_world_from_the_state():
    """At difficulty 1: aberrated lenses and tilts lower the true peak, the state's c_max is biased by at most
    train_bias_max, and an episode ends at train_success_fraction of the *true* aligned rate."""
    env = gym.make("mission/FiberAlignMission-v0", scenario=LEO).unwrapped
    cfg = LEO.controllers.sac_mission
    ratio_list: list[float] = []
    worlds, tilts = 0, []
    for seed in range(40):
        env.reset(seed=seed, options={"difficulty": 1.0})
        ratio_list.append(env.obs.max_rate_hz / env.true_max_rate_hz)
        worlds += env.bench.world is not None
        tilts.append(float(np.hypot(*env.bench.tilt_rad)))
        assert env.target_rate_hz == pytest.approx(cfg.train_success_fraction * env.bench.max_rate_hz)
    ratios = np.array(ratio_list)
    assert np.all(np.abs(ratios - 1.0) <= cfg.train_bias_max + 1e-12) and ratios.std() > 0.02  # a spread, inside the bound
    assert worlds == 40 and max(tilts) <= cfg.train_tilt_max_mrad * 1e-3 and max(tilts) > 0.5 * cfg.train_tilt_max_mrad * 1e-3
    env.reset(seed=1, options={"difficulty": 0.0})  # the benchmark's world: ideal lens, no tilt, no bias
    assert env.bench.world is None and env.obs.max_rate_hz == env.true_max_rate_hz
