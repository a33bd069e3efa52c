"""mission/FiberAlign-v0: the paper's MDP, checked by gymnasium and by hand."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mission.rl  # noqa: F401  (registers the environment)
from mission.controllers.config import SACConfig
from mission.controllers.mdp import apply_action, bonus_reward


def _env():
    return gym.make("mission/FiberAlign-v0", scenario="scenarios/leo.yaml")


def test_check_env_passes_without_warnings():
    env = _env()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def test_spaces_are_the_papers():
    env = _env()
    assert env.observation_space.shape == (20,)  # Methods: "the actor receives a 20D state"
    assert env.action_space.shape == (3,) and env.action_space.low.min() == -1 and env.action_space.high.max() == 1


def test_same_seed_same_rollout():
    def rollout(seed):
        env = _env()
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(20):
            obs, r, te, tr, _ = env.step(env.action_space.sample())
            out.append(np.append(obs, r))
            if te or tr:
                break
        return np.concatenate(out)

    assert np.array_equal(rollout(3), rollout(3))
    assert not np.array_equal(rollout(3), rollout(4))


def test_reward_is_bonus_minus_penalty():
    cfg = SACConfig()
    c_max = 20000.0
    s_b = c_max / 20
    # Methods: b = b0 * max(0, floor(dc / s_b)); r = b - p.
    assert bonus_reward(cfg, 5 * s_b + 1, 2 * s_b, c_max) == pytest.approx(0.6 * 3 - 0.01)
    assert bonus_reward(cfg, 1000.0, 5000.0, c_max) == pytest.approx(-0.01)
    assert bonus_reward(cfg, 1000.0, 1000.0 - 0.99 * s_b, c_max) == pytest.approx(-0.01)


def test_action_scaling_and_radius_clipping():
    cfg = SACConfig()
    r, th, z = apply_action(cfg, (50.0, 0.0, 1500.0), np.array([1.0, 0.5, -1.0]))
    assert (r, th, z) == pytest.approx((50 + 72, math.pi / 2, 1500 - 563))
    r, _, _ = apply_action(cfg, (30.0, 0.0, 1500.0), np.array([-1.0, 0.0, 0.0]))
    assert r == 0.0  # Methods: r(t+1) <- max(r(t+1), 0)


def test_step_costs_simulated_time_and_truncates_at_the_limit():
    env = _env()
    env.reset(seed=0)
    t0 = env.unwrapped.clock_s
    assert t0 == pytest.approx(31.0)  # the first reading is counted at the start
    _, _, te, tr, info = env.step(np.zeros(3, dtype=np.float32))
    assert info["time_s"] == pytest.approx(62.0)  # no move: one more 31 s count
    steps = 0
    while not (te or tr):
        env.unwrapped.bench.position = (400.0, 0.0, 3900.0)  # keep it far from aligned
        _, _, te, tr, info = env.step(np.zeros(3, dtype=np.float32))
        steps += 1
    assert tr and not te and info["time_s"] >= 3600.0
