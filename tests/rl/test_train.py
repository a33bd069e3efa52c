"""The trainer end to end with a tiny run: evaluation CSV, checkpoint, resume, export."""

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("stable_baselines3")
ROOT = Path(__file__).resolve().parents[2]


def _train(*args):
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "mission.train",
            "scenarios/smoke.yaml",
            "--quiet",
            "--set",
            "eval_every_steps=150",
            "--set",
            "eval_trials=3",
            "--set",
            "learning_starts=50",
            "--set",
            "batch_size=32",
            "--set",
            "hidden_units=32",
            *args,
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_train_checkpoint_resume_export(tmp_path):
    out = tmp_path / "run"
    first = _train("--steps", "150", "--seed", "3", "--out", str(out))
    assert first.returncode == 0, first.stderr
    unit = out / "checkpoint"  # one folder, renamed into place at once (issue 24 item 5)
    assert {p.name for p in unit.iterdir()} == {
        "checkpoint.pt",
        "replay_buffer.npz",
        "checkpoint.json",
        "eval.csv",
        "policy.safetensors",
        "policy.safetensors.json",
    }
    assert not list(out.rglob("*.pkl")) and not list(out.rglob("*.zip"))  # nothing that would need unpickling
    assert json.loads((out / "provenance.json").read_text())["seed"] == 3
    assert list(pd.read_csv(out / "eval.csv").steps) == [150]
    export = tmp_path / "p.safetensors"
    second = _train("--steps", "300", "--resume", str(out), "--export", str(export))
    assert second.returncode == 0, second.stderr
    assert "resuming" in second.stderr and "at step 150" in second.stderr
    evals = pd.read_csv(out / "eval.csv")
    assert list(evals.steps) == [150, 300]  # continued where it stopped, nothing repeated
    meta = json.loads((tmp_path / "p.safetensors.json").read_text())
    assert meta["observation_size"] == 20 and meta["steps"] in (150, 300) and "mission.train" in meta["command"]
    # the libraries its weights depend on, to the bit (benchmarks/policy_reproduce.py names those that differ)
    import numpy
    import torch

    assert meta["libraries"]["numpy"] == numpy.__version__ and meta["libraries"]["torch"] == torch.__version__
    assert meta["agent"] == "sac" and set(meta["weights_sha256_at_step"]) == set()  # no fingerprint step <= 300
    assert (tmp_path / "p.train.csv").is_file()


def test_bad_override_is_one_line(tmp_path):
    proc = _train("--steps", "10", "--out", str(tmp_path / "x"), "--set", "gamma=2")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "controllers.sac.gamma=2.0: must be >= 0 and <= 1" in proc.stderr.strip().splitlines()[-1]
    proc = _train("--steps", "10", "--resume", str(tmp_path / "nothing"))
    assert proc.returncode == 2 and "--resume" in proc.stderr and "no such folder" in proc.stderr


class _Payload:
    """Unpickling this runs code: it creates the file named by ``path``."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


def test_a_crafted_checkpoint_folder_runs_no_code(tmp_path):
    import hashlib
    import pickle

    import numpy as np

    from mission.rl.checkpoint import FORMAT

    out = tmp_path / "crafted"
    unit = out / "checkpoint"
    unit.mkdir(parents=True)
    sentinel = tmp_path / "pwned"
    # Every file a resume could read, each a pickle whose loading would create the sentinel file,
    # with a manifest that matches them (an attacker can compute SHA-256 too).
    for name in ("checkpoint.pt", "checkpoint.zip", "replay_buffer.pkl", "eval.csv"):
        (unit / name).write_bytes(pickle.dumps(_Payload(sentinel)))
    with open(unit / "replay_buffer.npz", "wb") as f:
        np.savez(f, rewards=np.array([_Payload(sentinel)], dtype=object))
    files = {p.name: {"sha256": hashlib.sha256(p.read_bytes()).hexdigest(), "bytes": p.stat().st_size} for p in unit.iterdir()}
    from mission.cli import scenario_with_sets
    from mission.rl.agents import make_agent

    tiny = ["eval_every_steps=150", "eval_trials=3", "learning_starts=50", "batch_size=32", "hidden_units=32"]
    hyper = make_agent("sac", scenario_with_sets(str(ROOT / "scenarios/smoke.yaml"), [f"controllers.sac.{t}" for t in tiny])).hyper()
    (unit / "checkpoint.json").write_text(
        json.dumps({"format": FORMAT, "hyper": hyper, "num_timesteps": 1, "n_updates": 0, "buffer_pos": 0, "buffer_full": False, "files": files})
    )
    proc = _train("--steps", "10", "--resume", str(out))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert not sentinel.exists()
    assert len(proc.stderr.strip().splitlines()) == 1 and "--resume" in proc.stderr
    assert "cannot be restored" in proc.stderr  # the manifest and settings matched: torch.load(weights_only) refused


def test_train_with_its_progress_bar(tmp_path):
    # SB3's progress bar needs tqdm and rich (the rl extra installs both): the README's command, not --quiet.
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mission.train",
            "scenarios/smoke.yaml",
            "--steps",
            "60",
            "--set",
            "eval_every_steps=60",
            "--set",
            "eval_trials=2",
            "--set",
            "learning_starts=20",
            "--set",
            "batch_size=16",
            "--set",
            "hidden_units=16",
            "--out",
            str(tmp_path / "bar"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "  steps: 60" in proc.stdout.splitlines()  # the readable summary train ends with


def test_hyperparameters_from_a_yaml_file_then_set(tmp_path):
    # issue 13: the agent's settings readable from an RL Zoo style YAML file; --set applies on top of it.
    hp = tmp_path / "hp.yaml"
    hp.write_text("learning_rate: 1.0e-3\nbatch_size: 16\nhidden_units: 16\n")
    out = tmp_path / "hp_run"
    proc = _train("--steps", "60", "--out", str(out), "--hyperparams", str(hp), "--set", "batch_size=24")
    assert proc.returncode == 0, proc.stderr[-2000:]
    import yaml

    sac = yaml.safe_load((out / "scenario.resolved.yaml").read_text())["controllers"]["sac"]
    assert sac["learning_rate"] == 1e-3 and sac["hidden_units"] == 32 and sac["batch_size"] == 24  # --set wins over the file
    bad = tmp_path / "bad.yaml"
    bad.write_text("learning_rat: 1\n")
    proc = _train("--steps", "10", "--out", str(tmp_path / "x"), "--hyperparams", str(bad))
    assert proc.returncode == 2 and "did you mean 'learning_rate'?" in proc.stderr and "Traceback" not in proc.stderr


def test_tensorboard_logging(tmp_path):
    proc = _train("--steps", "60", "--out", str(tmp_path / "tb_run"), "--tensorboard", str(tmp_path / "tb"))
    try:
        import tensorboard  # noqa: F401
    except ImportError:
        assert proc.returncode == 2 and "needs the 'tensorboard' extra" in proc.stderr
        return
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert list((tmp_path / "tb").rglob("events.out.tfevents.*"))  # SB3 wrote its scalars
