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
    cfg = dataclasses.replace(
        sc.controllers.sac_mission, eval_every_steps=150, eval_trials=3, learning_starts=50, batch_size=32, hidden_units=32, curriculum_steps=300
    )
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


def test_every_flag_holds_for_sac_mission(tmp_path):
    # issue 19: --sb3-defaults, --tensorboard and --quiet were silently dropped for sac_mission.
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    out, export = tmp_path / "run", tmp_path / "p.safetensors"
    args = [
        sys.executable,
        "-m",
        "mission",
        "train",
        "scenarios/smoke.yaml",
        "--agent",
        "sac_mission",
        "--steps",
        "60",
        "--set",
        "eval_every_steps=60",
        "--set",
        "eval_trials=2",
        "--set",
        "curriculum_steps=60",
        "--out",
        str(out),
        "--export",
        str(export),
        "--sb3-defaults",
    ]
    try:
        import tensorboard  # noqa: F401

        args += ["--tensorboard", str(tmp_path / "tb")]
    except ImportError:
        pass
    proc = subprocess.run(args, cwd=root, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "step 60: benchmark AUC" in proc.stderr  # not --quiet: a line per evaluation
    lines = proc.stdout.splitlines()  # the readable summary: one "  name: value" line per result key, as for sac
    assert "  agent: sac_mission" in lines and "  steps: 60" in lines and "  best evaluation at step: 60" in lines
    hyper = json.loads((out / "checkpoint" / "checkpoint.json").read_text())["hyper"]
    assert hyper == {"agent": "sac_mission", "sb3_defaults": True, "net_arch": None}
    from mission.controllers.sac import Policy

    assert Policy.load(export).weights[0][0].shape[0] == 256  # SB3's default 2 x 256, not the section's hidden_units
    prov = json.loads((out / "provenance.json").read_text())
    assert prov["agent"] == "sac_mission" and "--agent sac_mission" in prov["command"]
    if "--tensorboard" in args:
        assert list((tmp_path / "tb").rglob("events.out.tfevents.*"))
    quiet = subprocess.run(
        args[:-2] + ["--quiet", "--force"] if "--tensorboard" in args else args + ["--quiet", "--force"], cwd=root, capture_output=True, text=True, timeout=600
    )
    assert quiet.returncode == 0 and "step 60" not in quiet.stderr, quiet.stderr[-2000:]


def test_the_old_sac_mission_command_line_is_the_one_trainers():
    # issue 22: the shipped policy's recorded command (python -m mission.rl.train_mission ... --agent sac_mission)
    # did not parse; it now runs `mission train ... --agent sac_mission`.
    from mission.cli.train import _parser
    from mission.rl.train_mission import as_train_argv

    old = "scenarios/leo.yaml --agent sac_mission --steps 70000 --seed 2026 --out /tmp/t --export /tmp/p.safetensors"
    args = _parser().parse_args(as_train_argv(old.split()))
    assert (args.agent, args.steps, args.seed, args.out, args.resume) == ("sac_mission", 70000, 2026, "/tmp/t", None)
    args = _parser().parse_args(as_train_argv("scenarios/leo.yaml --out /tmp/t --resume".split()))
    assert args.resume == "/tmp/t" and args.out is None
