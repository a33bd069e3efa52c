"""The trainer end to end with a tiny run: evaluation CSV, checkpoint, resume, export."""

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("stable_baselines3")
ROOT = Path(__file__).resolve().parents[1]


def _train(*args):
    return subprocess.run([sys.executable, "-m", "mission.train", "scenarios/smoke.yaml", "--quiet",
                           "--set", "eval_every_steps=150", "--set", "eval_trials=3", "--set", "learning_starts=50",
                           "--set", "batch_size=32", "--set", "hidden_units=32", *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_train_checkpoint_resume_export(tmp_path):
    out = tmp_path / "run"
    first = _train("--steps", "150", "--seed", "3", "--out", str(out))
    assert first.returncode == 0, first.stderr
    assert (out / "checkpoint.zip").is_file() and (out / "replay_buffer.pkl").is_file()
    assert list(pd.read_csv(out / "eval.csv").steps) == [150]
    export = tmp_path / "p.safetensors"
    second = _train("--steps", "300", "--resume", str(out), "--export", str(export))
    assert second.returncode == 0, second.stderr
    assert "resuming" in second.stderr and "at step 150" in second.stderr
    evals = pd.read_csv(out / "eval.csv")
    assert list(evals.steps) == [150, 300]  # continued where it stopped, nothing repeated
    meta = json.loads((tmp_path / "p.safetensors.json").read_text())
    assert meta["observation_size"] == 20 and meta["steps"] in (150, 300) and "mission.train" in meta["command"]
    assert (tmp_path / "p.train.csv").is_file()


def test_bad_override_is_one_line(tmp_path):
    proc = _train("--steps", "10", "--out", str(tmp_path / "x"), "--set", "gamma=2")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "controllers.sac.gamma=2.0: must be >= 0 and <= 1" in proc.stderr.strip().splitlines()[-1]
    proc = _train("--steps", "10", "--resume", str(tmp_path / "nothing"))
    assert proc.returncode == 2 and "--resume" in proc.stderr and "no such folder" in proc.stderr
