"""Issue 22: every shipped policy's JSON records a supported ``mission train`` command, and a run records its fingerprints."""

import json
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from mission.cli.train import _parser
from mission.controllers.sac import SHIPPED_POLICIES

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", sorted(p.name for p in SHIPPED_POLICIES.glob("*.safetensors.json")))
def test_the_recorded_command_parses_as_mission_train(name):
    meta = json.loads((SHIPPED_POLICIES / name).read_text())
    words = shlex.split(meta["command"])
    prog = next(i for i, w in enumerate(words) if w in ("train", "mission.train"))  # mission train | python -m mission.train
    args = _parser().parse_args(words[prog + 1 :])
    assert args.seed == meta["seed"] and args.steps >= meta["steps"]
    assert args.agent == meta.get("agent", "sac")


def test_a_run_records_the_weights_sha256_it_passed_at_each_fingerprint_step(tmp_path):
    pytest.importorskip("stable_baselines3")
    export = tmp_path / "p.safetensors"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mission",
            "train",
            "scenarios/smoke.yaml",
            "--quiet",
            "--steps",
            "1000",
            "--set",
            "eval_every_steps=1000",
            "--set",
            "eval_trials=2",
            "--set",
            "learning_starts=50",
            "--set",
            "batch_size=16",
            "--set",
            "hidden_units=16",
            "--out",
            str(tmp_path / "run"),
            "--export",
            str(export),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    meta = json.loads(Path(str(export) + ".json").read_text())
    # The export is the step-1000 actor; its fingerprint was taken without writing a file, and must be the file's.
    assert meta["weights_sha256_at_step"] == {"1000": meta["weights_sha256"]}
    assert "mission train scenarios/smoke.yaml" in meta["command"] and len(meta["scenario_sha256"]) == 64  # as typed
