"""The sac_mission trainer end to end with a tiny run: both held-out AUCs, checkpoint, resume, export."""

import dataclasses
import json

import pandas as pd
import pytest

pytest.importorskip("stable_baselines3")

from mission.controllers.sac_mission import SACMissionController  # noqa: E402
from mission.rl.train_mission import train_mission  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402


def test_train_mission_checkpoint_resume_export(tmp_path):
    sc = load_scenario("scenarios/smoke.yaml")
    cfg = dataclasses.replace(sc.controllers.sac_mission, eval_every_steps=150, eval_trials=3, learning_starts=50,
                              batch_size=32, hidden_units=32, curriculum_steps=300)
    sc = dataclasses.replace(sc, controllers=dataclasses.replace(sc.controllers, sac_mission=cfg))
    out, export = tmp_path / "run", tmp_path / "p.safetensors"
    train_mission(sc, steps=150, seed=3, out=out, argv=["tiny"])
    res = train_mission(sc, steps=300, seed=3, out=out, export=export, argv=["tiny"], resume=True)
    evals = pd.read_csv(out / "eval.csv")
    assert list(evals.steps) == [150, 300] and list(evals.difficulty) == [0.5, 1.0]  # the curriculum went on
    assert {"benchmark_auc", "mission_auc", "benchmark_fallback_fraction"} <= set(evals.columns)
    assert res["steps"] == 300
    meta = json.loads((tmp_path / "p.safetensors.json").read_text())
    assert meta["agent"] == "sac_mission" and meta["command"] == "mission train tiny"
    assert (tmp_path / "p.train.csv").is_file()
    # The exported file is a sac_mission policy for this scenario (checked on load).
    SACMissionController.from_config(dataclasses.replace(cfg, model_path=str(export)))
