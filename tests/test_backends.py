"""Training backends: SBX's actor exports to the same policy file, with the same actions."""

import numpy as np
import pytest

from mission.controllers.sac import Policy
from mission.errors import MissionError


def test_sbx_actor_exports_to_the_same_policy():
    pytest.importorskip("sbx")
    import gymnasium as gym

    import mission.rl  # noqa: F401
    from mission.rl.backends import actor_state_dict, sac_class

    SAC, kwargs = sac_class("sbx")
    env = gym.make("mission/FiberAlign-v0", scenario="scenarios/leo.yaml")
    model = SAC("MlpPolicy", env, seed=0, policy_kwargs=dict(net_arch=[32, 32]), **kwargs)
    policy = Policy.from_state_dict(actor_state_dict(model), {})
    obs = np.stack([env.observation_space.sample() for _ in range(16)])
    expected, _ = model.predict(obs, deterministic=True)
    assert np.allclose(policy.act(obs), expected, atol=1e-5)


def test_unknown_backend_is_one_line():
    from mission.rl.backends import sac_class

    with pytest.raises(MissionError, match=r"--backend='tf': choose from sb3, sbx"):
        sac_class("tf")


def test_sbx_trains_checkpoints_resumes_and_exports(tmp_path):
    pytest.importorskip("sbx")
    import dataclasses
    import json

    import pandas as pd

    from mission.rl.train import train
    from mission.scenario import load_scenario

    sc = load_scenario("scenarios/smoke.yaml")
    sac = dataclasses.replace(sc.controllers.sac, eval_every_steps=150, eval_trials=3, learning_starts=50,
                              batch_size=32, hidden_units=32)
    sc = dataclasses.replace(sc, controllers=dataclasses.replace(sc.controllers, sac=sac))
    out, export = tmp_path / "run", tmp_path / "p.safetensors"
    train(sc, steps=150, seed=3, out=out, progress=False, backend="sbx")
    train(sc, steps=300, resume=out, export=export, progress=False, backend="sbx")
    assert list(pd.read_csv(out / "eval.csv").steps) == [150, 300]
    meta = json.loads((tmp_path / "p.safetensors.json").read_text())
    assert meta["backend"] == "sbx" and meta["observation_size"] == 20
    assert Policy.load(export).act(np.zeros(20)).shape == (3,)
