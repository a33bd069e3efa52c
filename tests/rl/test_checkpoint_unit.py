"""Issue 24 item 5: a training checkpoint is one unit, and every write error is one line.

Each failure of the one-file-at-a-time checkpoint is reproduced here (a kill between two of
its files, a checkpoint torn by mixing two steps' files, a full disk as torch, safetensors,
numpy and the kernel report it); each must give one line and a non-zero exit, and a resume
must continue from the last complete checkpoint without repeating an evaluation.
"""

import errno
import json
import resource
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("stable_baselines3")

from mission.cli.train import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SMOKE = str(ROOT / "scenarios" / "smoke.yaml")
TINY = [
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
]


def _train(*args):
    return main([SMOKE, *TINY, *args])


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and len(err.splitlines()) == 1, err[-1500:]
    return err


def test_a_kill_while_checkpointing_keeps_the_last_complete_checkpoint(tmp_path, monkeypatch, capsys):
    out = tmp_path / "run"
    real_savez, calls = np.savez, []

    def killed_on_the_second_checkpoint(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:  # the replay buffer of the step-300 checkpoint: the process dies here
            raise KeyboardInterrupt
        return real_savez(*args, **kwargs)

    monkeypatch.setattr(np, "savez", killed_on_the_second_checkpoint)
    assert _train("--steps", "300", "--seed", "3", "--out", str(out)) == 130
    monkeypatch.setattr(np, "savez", real_savez)
    capsys.readouterr()
    assert _train("--steps", "300", "--resume", str(out)) == 0
    assert "resuming" in capsys.readouterr().err
    evals = pd.read_csv(out / "eval.csv")
    assert list(evals.steps) == [150, 300]  # resumed from 150, the step-300 evaluation not repeated
    meta = json.loads((out / "checkpoint" / "checkpoint.json").read_text())
    assert meta["num_timesteps"] == 300 and list(pd.read_csv(out / "checkpoint" / "eval.csv").steps) == [150, 300]


def test_a_torn_checkpoint_is_refused_in_one_line(tmp_path, capsys):
    out = tmp_path / "run"
    assert _train("--steps", "150", "--seed", "3", "--out", str(out)) == 0
    [old_buffer] = list(out.rglob("replay_buffer.npz"))
    kept = tmp_path / "step150.npz"
    shutil.copyfile(old_buffer, kept)
    assert _train("--steps", "300", "--resume", str(out)) == 0
    capsys.readouterr()
    # What a kill between two renames of a one-file-at-a-time checkpoint leaves: files of two steps.
    [buffer] = list(out.rglob("replay_buffer.npz"))
    shutil.copyfile(kept, buffer)
    assert _train("--steps", "450", "--resume", str(out)) == 2
    err = _one_line(capsys)
    assert "--resume" in err and "torn" in err and "replay_buffer.npz" in err


def test_a_checkpoint_without_its_manifest_is_refused(tmp_path, capsys):
    out = tmp_path / "run"
    assert _train("--steps", "150", "--seed", "3", "--out", str(out)) == 0
    (out / "checkpoint" / "checkpoint.json").unlink()
    capsys.readouterr()
    assert _train("--steps", "300", "--resume", str(out)) == 2
    assert "torn" in _one_line(capsys)


def _full_disk_torch(*args, **kwargs):
    raise RuntimeError("[enforce fail at inline_container.cc:778] . PytorchStreamWriter failed writing file data/3: file write failed")


def _full_disk_safetensors(*args, **kwargs):
    from safetensors import SafetensorError

    raise SafetensorError('Error while serializing: IoError(Os { code: 28, kind: StorageFull, message: "No space left on device" })')


def _full_disk_numpy(*args, **kwargs):
    raise OSError(errno.ENOSPC, "No space left on device")


@pytest.mark.parametrize(
    "target, fake", [("torch.save", _full_disk_torch), ("safetensors.numpy.save_file", _full_disk_safetensors), ("numpy.savez", _full_disk_numpy)]
)
def test_a_full_disk_is_one_line_whatever_reports_it(tmp_path, monkeypatch, capsys, target, fake):
    monkeypatch.setattr(target, fake)
    rc = _train("--steps", "150", "--seed", "3", "--out", str(tmp_path / "run"))
    err = _one_line(capsys)
    assert rc == 2 and "cannot write" in err and str(tmp_path / "run") in err


def test_a_full_disk_while_exporting_is_one_line(tmp_path, monkeypatch, capsys):
    import safetensors.numpy

    real, calls = safetensors.numpy.save_file, []

    def fails_on_export(tensors, path, *a, **k):
        calls.append(path)
        if "exported" in str(path):
            _full_disk_safetensors()
        return real(tensors, path, *a, **k)

    monkeypatch.setattr(safetensors.numpy, "save_file", fails_on_export)
    export = tmp_path / "exported" / "p.safetensors"
    rc = _train("--steps", "150", "--seed", "3", "--out", str(tmp_path / "run"), "--export", str(export))
    err = _one_line(capsys)
    assert rc == 2 and str(export) in err and "SafetensorError" in err
    assert not export.exists()


def test_a_real_file_size_limit_is_one_line(tmp_path):
    # The kernel refuses writes past RLIMIT_FSIZE (EFBIG) as it does on a full disk: torch's writer
    # meets it first (checkpoint.pt is the largest file) and reports a RuntimeError.
    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))

    proc = subprocess.run(
        [sys.executable, "-m", "mission.train", SMOKE, *TINY, "--steps", "150", "--out", str(tmp_path / "run")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
        preexec_fn=limit,
    )
    err = proc.stderr.strip()
    assert proc.returncode == 2 and "Traceback" not in err and len(err.splitlines()) == 1, err[-1500:]
    assert "cannot write" in err
    assert not (tmp_path / "run" / "checkpoint").exists()  # nothing half-written was put in place


def test_a_kill_between_the_two_renames_resumes_from_the_complete_folder(tmp_path, capsys):
    # The one moment with no DIR/checkpoint: the last one moved aside, the new one not yet in place.
    out = tmp_path / "run"
    assert _train("--steps", "150", "--seed", "3", "--out", str(out)) == 0
    (out / "checkpoint").rename(out / ".checkpoint.previous")
    assert _train("--steps", "300", "--resume", str(out)) == 0
    assert "at step 150" in capsys.readouterr().err
    assert list(pd.read_csv(out / "eval.csv").steps) == [150, 300]
    assert (out / "checkpoint").is_dir() and not (out / ".checkpoint.previous").exists()
