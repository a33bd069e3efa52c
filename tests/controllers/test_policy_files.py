"""Tampered, damaged or foreign policy files are refused in full, one line each (issue 12)."""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from safetensors.numpy import load_file, save_file

from mission.controllers.sac import SHIPPED_POLICIES, Policy
from mission.errors import ModelFileError

SHIPPED = SHIPPED_POLICIES / "sac_leo.safetensors"


def _copy(tmp_path: Path) -> Path:
    dst = tmp_path / "p.safetensors"
    shutil.copy(SHIPPED, dst)
    shutil.copy(str(SHIPPED) + ".json", str(dst) + ".json")
    return dst


def _rehash(path: Path) -> None:
    """Record the file's true hash, as a careful forger would: the other checks must still catch it."""
    meta_path = Path(str(path) + ".json")
    meta = json.loads(meta_path.read_text())
    meta["weights_sha256"] = hashlib.sha256(path.read_bytes()).hexdigest()
    meta_path.write_text(json.dumps(meta))


def _save(path: Path, tensors: dict) -> None:
    save_file({k: np.ascontiguousarray(v, dtype=np.float32) for k, v in tensors.items()}, str(path))
    _rehash(path)


def test_the_shipped_policy_passes():
    assert Policy.load(SHIPPED).obs_size == 20


def _flip_byte(p: Path) -> None:
    data = bytearray(p.read_bytes())
    data[len(data) // 2] ^= 0x01
    p.write_bytes(bytes(data))


def _nan_weight(p: Path) -> None:
    t = load_file(str(p))
    t["mu.weight"][0, 0] = np.nan
    _save(p, t)


def _inf_bias(p: Path) -> None:
    t = load_file(str(p))
    t["latent_pi.2.bias"][3] = np.inf
    _save(p, t)


def _wrong_shapes(p: Path) -> None:
    t = load_file(str(p))
    t["latent_pi.2.weight"] = t["latent_pi.2.weight"][:, :100]
    _save(p, t)


def _missing_layer(p: Path) -> None:
    t = load_file(str(p))
    del t["mu.bias"]
    _save(p, t)


def _four_actions(p: Path) -> None:
    t = load_file(str(p))
    t["mu.weight"] = np.vstack([t["mu.weight"], t["mu.weight"][:1]])
    t["mu.bias"] = np.append(t["mu.bias"], 0.0)
    _save(p, t)


def _truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[:1000])


def _not_safetensors(p: Path) -> None:
    p.write_bytes(b"\x80\x04\x95 this is a pickle, not tensors")
    _rehash(p)


def _json_is_a_list(p: Path) -> None:
    Path(str(p) + ".json").write_text("[1, 2, 3]")


def _json_without_mdp(p: Path) -> None:
    meta_path = Path(str(p) + ".json")
    meta = json.loads(meta_path.read_text())
    del meta["mdp"]
    meta_path.write_text(json.dumps(meta))


def _json_not_json(p: Path) -> None:
    Path(str(p) + ".json").write_text("{mdp: oops")


def _json_missing(p: Path) -> None:
    Path(str(p) + ".json").unlink()


def _json_binary(p: Path) -> None:
    Path(str(p) + ".json").write_bytes(b"\xff\xfe\x00garbage")


def _no_hash(p: Path) -> None:
    meta_path = Path(str(p) + ".json")
    meta = json.loads(meta_path.read_text())
    del meta["weights_sha256"]
    meta_path.write_text(json.dumps(meta))


def _huge(p: Path) -> None:
    with open(p, "ab") as f:
        f.truncate(60_000_000)


@pytest.mark.parametrize(
    "tamper, message",
    [
        (_flip_byte, "do not match the sha256"),
        (_nan_weight, "NaN or infinite weights"),
        (_inf_bias, "NaN or infinite weights"),
        (_wrong_shapes, "do not chain"),
        (_missing_layer, "not the actor's"),
        (_four_actions, "gives 4 actions, not 3"),
        (_truncate, "do not match the sha256"),
        (_not_safetensors, "not a safetensors file"),
        (_json_is_a_list, "must be an object with an 'mdp' section"),
        (_json_without_mdp, "must be an object with an 'mdp' section"),
        (_json_not_json, "is not valid JSON"),
        (_json_missing, "not found"),
        (_json_binary, "not UTF-8"),
        (_no_hash, "do not match the sha256"),
        (_huge, "more than a policy"),
    ],
)
def test_a_bad_policy_file_is_one_line(tmp_path, tamper, message):
    path = _copy(tmp_path)
    tamper(path)
    with pytest.raises(ModelFileError) as err:
        Policy.load(path)
    text = str(err.value)
    assert message in text and "\n" not in text and len(text) < 300


def test_the_cli_refuses_a_tampered_policy_before_any_work(tmp_path, root):
    path = _copy(tmp_path)
    _flip_byte(path)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mission",
            "benchmark",
            "scenarios/smoke.yaml",
            "--controllers",
            "sac",
            "--trials",
            "2",
            "--out",
            str(tmp_path / "out"),
            "--set",
            f"controllers.sac.model_path={path}",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=root,
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "sha256" in proc.stderr
    assert not (tmp_path / "out").exists()  # nothing written
