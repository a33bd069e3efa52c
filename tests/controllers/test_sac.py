"""The SAC policy file: weights only, numpy inference equal to SB3's, clear errors."""

import numpy as np
import pytest

from mission.controllers.config import SACConfig
from mission.controllers.sac import Policy, SACController
from mission.errors import ModelFileError
from mission.scenario import load_scenario


def _random_policy(rng, obs=20, hidden=8):
    state = {
        "latent_pi.0.weight": rng.normal(size=(hidden, obs)),
        "latent_pi.0.bias": rng.normal(size=hidden),
        "latent_pi.2.weight": rng.normal(size=(hidden, hidden)),
        "latent_pi.2.bias": rng.normal(size=hidden),
        "mu.weight": rng.normal(size=(3, hidden)),
        "mu.bias": rng.normal(size=3),
    }
    cfg = SACConfig()
    meta = {"mdp": {k: getattr(cfg, k) for k in ("t_step_s", "r_step_max_um", "observations")}}
    return Policy.from_state_dict(state, meta)


def test_numpy_forward_matches_stable_baselines3():
    pytest.importorskip("torch")
    sb3 = pytest.importorskip("stable_baselines3")
    import gymnasium as gym

    import mission.rl  # noqa: F401  (registers the environment)

    env = gym.make("mission/FiberAlign-v0", scenario="scenarios/leo.yaml")
    model = sb3.SAC("MlpPolicy", env, seed=0, device="cpu", policy_kwargs=dict(net_arch=[32, 32]))
    policy = Policy.from_state_dict(model.actor.state_dict(), {})
    obs = np.stack([env.observation_space.sample() for _ in range(16)])
    expected, _ = model.predict(obs, deterministic=True)
    assert np.allclose(policy.act(obs), expected, atol=1e-5)


def test_save_load_round_trip_is_weights_only(tmp_path):
    policy = _random_policy(np.random.default_rng(0))
    path = policy.save(tmp_path / "p.safetensors")
    assert (tmp_path / "p.safetensors.json").is_file()
    assert path.read_bytes()[8:9] == b"{"  # safetensors: an 8-byte header length, then a JSON header, then raw tensors
    back = Policy.load(path)
    x = np.random.default_rng(1).normal(size=20)
    assert np.allclose(back.act(x), policy.act(x), atol=1e-5)


def test_missing_model_says_how_to_train_one(tmp_path):
    with pytest.raises(ModelFileError, match=r"not found: retrain to a new file: mission train SCENARIO.yaml --export NEW.safetensors"):
        Policy.load(tmp_path / "none.safetensors")


def test_corrupt_model_is_a_one_line_error(tmp_path):
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"not a tensor file")
    (tmp_path / "bad.safetensors.json").write_text("{}")
    with pytest.raises(ModelFileError, match=r"is not a mission policy file"):
        Policy.load(bad)


def test_mismatched_mdp_is_refused(tmp_path):
    policy = _random_policy(np.random.default_rng(0))
    with pytest.raises(ModelFileError, match=r"trained with t_step_s=31.0, the scenario has controllers.sac.t_step_s=10.0"):
        policy.check(SACConfig(t_step_s=10.0), tmp_path / "p.safetensors")
    with pytest.raises(ModelFileError, match=r"expects a 20-D state; the scenario's MDP has 12-D"):
        policy.check(SACConfig(observations=3), tmp_path / "p.safetensors")


def test_shipped_policy_loads_for_leo():
    controller = SACController.from_config(load_scenario("scenarios/leo.yaml").controllers.sac)
    meta = controller.policy.meta
    assert meta["steps"] <= 500_000 and " mission train " in f" {meta['command']} "  # issue: trained in <= 500 000 steps
    assert controller.policy.obs_size == 20
