"""Training checkpoints: one unit, written at once, resumed without unpickling anything.

stable-baselines3's own ``SAC.save`` / ``save_replay_buffer`` write cloudpickle and pickle:
loading a crafted folder would run its code. Here a checkpoint is the folder
``DIR/checkpoint/`` of plain files:

* ``checkpoint.pt``: every tensor of the model (policy, critics, targets, entropy coefficient)
  and the optimizers' states, written with ``torch.save`` and read back with
  ``torch.load(weights_only=True)``, which builds tensors and plain containers only;
* ``replay_buffer.npz``: the replay buffer's arrays, read with ``numpy.load(allow_pickle=False)``;
* ``eval.csv``: the evaluation table up to this step;
* ``policy.safetensors`` (+ ``.json``): the best policy so far (weights only);
* ``checkpoint.json``, written last: the counters (steps, gradient updates, buffer position),
  the hyper-parameters the model was built with (checked against the resuming command's) and
  the manifest, the SHA-256 and size of every other file.

**One unit** (issue 24): the folder is built as ``DIR/.checkpoint.partial/`` (each file
flushed to disk), then renamed into place (the last one moved aside first, then removed); a
kill at any moment leaves the last complete checkpoint, never a mixture of two. ``--resume``
reads only a folder whose files all match their manifest; a torn or altered one is refused
with one line. ``DIR/eval.csv`` and ``DIR/policy.safetensors`` beside it are copies for the
reader, rewritten from the checkpoint on resume. A write error (a full disk: ``OSError``,
torch's ``RuntimeError``, safetensors' ``SafetensorError``) is one :class:`MissionError` line.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MissionError

__all__ = [
    "save_checkpoint",
    "load_checkpoint",
    "verify_checkpoint",
    "Restored",
    "write_errors",
    "FOLDER",
    "CHECKPOINT",
    "BUFFER",
    "META",
    "EVAL",
    "BEST",
    "FORMAT",
]

FOLDER, PARTIAL, PREVIOUS = "checkpoint", ".checkpoint.partial", ".checkpoint.previous"
CHECKPOINT, BUFFER, META, EVAL, BEST = "checkpoint.pt", "replay_buffer.npz", "checkpoint.json", "eval.csv", "policy.safetensors"
FORMAT = "mission SAC checkpoint v2 (one folder: torch weights_only + npz + csv + safetensors; manifest last; no pickle)"
_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _write_error_types() -> tuple[type[BaseException], ...]:
    types: list[type[BaseException]] = [OSError, RuntimeError]
    try:
        from safetensors import SafetensorError

        types.append(SafetensorError)
    except ImportError:  # pragma: no cover - safetensors is a core dependency
        pass
    return tuple(types)


@contextlib.contextmanager
def write_errors(path: Path, what: str) -> Iterator[None]:
    """Turn a failed write inside the block (full disk, read-only folder, ...) into one MissionError line.

    torch reports a full disk as ``RuntimeError`` ("PytorchStreamWriter failed writing file"),
    safetensors as ``SafetensorError``, numpy and the rest as ``OSError``.
    """
    try:
        yield
    except MissionError:
        raise
    except _write_error_types() as exc:
        text = exc.strerror if isinstance(exc, OSError) and exc.strerror else " ".join(str(exc).split())
        why = text[-100:] or type(exc).__name__
        raise MissionError(
            f"{path}: cannot write {what} ({type(exc).__name__}: {why}); free some space or choose "
            "another folder with --out (the last complete checkpoint is kept: --resume continues "
            "from it)"
        ) from None


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _model_state(model: Any) -> dict[str, Any]:
    return {
        "policy": model.policy.state_dict(),
        "actor_optimizer": model.actor.optimizer.state_dict(),
        "critic_optimizer": model.critic.optimizer.state_dict(),
        "log_ent_coef": model.log_ent_coef.detach().clone() if model.log_ent_coef is not None else None,
        "ent_coef_optimizer": model.ent_coef_optimizer.state_dict() if model.ent_coef_optimizer is not None else None,
    }


def save_checkpoint(
    model: Any, out: Path, hyper: dict[str, Any], seed: int, rows: list[dict[str, Any]], best: Any = None, extra: dict[str, Any] | None = None
) -> Path:
    """Write the checkpoint folder ``out/checkpoint`` as one unit (see the module docstring).

    Args:
        model: the SB3 SAC model.
        out: the run folder.
        hyper: the settings the model was built with.
        seed: the run's training seed.
        rows: the evaluation table so far (its last row is this step's).
        best: the best :class:`~mission.controllers.sac.Policy` so far (None: none yet).
        extra: more counters for the trainer (kept in ``checkpoint.json``).

    Returns:
        the checkpoint folder.

    Raises:
        MissionError: a write failed (one line; the last complete checkpoint is kept).
    """
    import pandas as pd
    import torch

    out = Path(out)
    final, partial, previous = out / FOLDER, out / PARTIAL, out / PREVIOUS
    with write_errors(final, "the checkpoint"):
        if partial.exists():
            shutil.rmtree(partial)
        partial.mkdir(parents=True)
        torch.save(_model_state(model), partial / CHECKPOINT)
        buf = model.replay_buffer
        upto = buf.buffer_size if buf.full else buf.pos
        with open(partial / BUFFER, "wb") as f:
            np.savez(f, **{name: getattr(buf, name)[:upto] for name in _BUFFER_ARRAYS})
        pd.DataFrame(rows).to_csv(partial / EVAL, index=False)
        if best is not None:
            best.save(partial / BEST)
        names = sorted(p.name for p in partial.iterdir())
        for name in names:
            _fsync(partial / name)
        manifest = {name: {"sha256": _sha256(partial / name), "bytes": (partial / name).stat().st_size} for name in names}
        meta = {
            "format": FORMAT,
            "num_timesteps": int(model.num_timesteps),
            "n_updates": int(model._n_updates),
            "buffer_pos": int(buf.pos),
            "buffer_full": bool(buf.full),
            "buffer_size": int(buf.buffer_size),
            "hyper": hyper,
            "seed": int(seed),
            "extra": extra or {},
            "files": manifest,
        }
        (partial / META).write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        _fsync(partial / META)
        _fsync(partial)
        if final.exists():  # (without it, PREVIOUS may be the only complete checkpoint: kept until the swap)
            if previous.exists():
                shutil.rmtree(previous)
            os.replace(final, previous)
        os.replace(partial, final)  # the moment the new checkpoint exists: all of it or none
        _fsync(out)
        if previous.exists():
            shutil.rmtree(previous)
    return final


@dataclass
class Restored:
    """What a resumed run reads back besides the model: its seed, evaluation table and best policy."""

    folder: Path
    seed: int
    rows: list[dict[str, Any]] = field(default_factory=list)
    best_path: Path | None = None
    extra: dict[str, Any] = field(default_factory=dict)


def _folder_of(out: Path, where: str) -> Path:
    for name in (FOLDER, PREVIOUS):  # PREVIOUS alone: stopped between the two renames; it is complete
        if (out / name).is_dir():
            return out / name
    if (out / CHECKPOINT).is_file() or (out / META).is_file():
        raise MissionError(f"{where}: the checkpoint there is in the older one-file-at-a-time layout, which a kill can leave torn; start a new run")
    if (out / PARTIAL).is_dir():
        raise MissionError(f"{where}: the run was stopped while writing its first checkpoint (only {PARTIAL} is there); start a new run")
    raise MissionError(f"{where}: no {FOLDER}/ there; start a run with --out {out} first")


def _verified_meta(folder: Path, where: str) -> dict[str, Any]:
    try:
        meta = json.loads((folder / META).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MissionError(f"{where}: the checkpoint is torn ({FOLDER}/{META} is missing); start a new run") from None
    except (OSError, ValueError, RecursionError) as exc:
        raise MissionError(f"{where}: {FOLDER}/{META} is not readable ({type(exc).__name__}); start a new run") from None
    files = meta.get("files") if isinstance(meta, dict) else None
    if not isinstance(files, dict) or meta.get("format") != FORMAT:
        raise MissionError(f"{where}: {FOLDER}/{META} is not a mission checkpoint manifest; start a new run")
    for name in (CHECKPOINT, BUFFER, EVAL):
        if name not in files:
            raise MissionError(f"{where}: the checkpoint is torn ({name} is not in its manifest); start a new run")
    for name, entry in files.items():
        path = folder / str(name)
        ok = (
            isinstance(entry, dict)
            and path.is_file()
            and path.parent == folder
            and path.stat().st_size == entry.get("bytes")
            and _sha256(path) == entry.get("sha256")
        )
        if not ok:
            raise MissionError(f"{where}: the checkpoint is torn or altered ({FOLDER}/{name} does not match its manifest); start a new run")
    return meta


def verify_checkpoint(out: Path, hyper: dict[str, Any]) -> tuple[Path, dict[str, Any]]:
    """The checkpoint folder of ``out`` and its manifest, checked (every file, the settings) before any model is built.

    Raises:
        MissionError: a missing, torn, altered or foreign checkpoint, or different hyper-parameters.
    """
    out = Path(out)
    where = f"--resume {out}"
    folder = _folder_of(out, where)
    meta = _verified_meta(folder, where)
    if meta.get("hyper") != json.loads(json.dumps(hyper)):
        got = meta.get("hyper")
        theirs: dict[str, Any] = got if isinstance(got, dict) else {}
        diff = sorted(k for k in set(hyper) | set(theirs) if theirs.get(k) != hyper.get(k))
        raise MissionError(
            f"{where}: the checkpoint was trained with other settings ({', '.join(diff[:4]) or 'format'}); "
            "resume with the same scenario, --agent and --set options"
        )
    return folder, meta


def load_checkpoint(model: Any, out: Path, hyper: dict[str, Any]) -> Restored:
    """Restore a freshly built model from ``out``'s checkpoint (built with the same ``hyper``); nothing is unpickled.

    Returns:
        the run's seed (its held-out evaluation sets follow from it), evaluation table and best policy.

    Raises:
        MissionError: a missing, torn, damaged or foreign checkpoint, or different hyper-parameters.
    """
    import pandas as pd
    import torch

    where = f"--resume {out}"
    folder, meta = verify_checkpoint(out, hyper)
    try:
        with warnings.catch_warnings():  # a refused pickle also warns (several lines); the error below says it
            warnings.simplefilter("ignore")
            state = torch.load(folder / CHECKPOINT, map_location="cpu", weights_only=True)
        model.policy.load_state_dict(state["policy"])
        model.actor.optimizer.load_state_dict(state["actor_optimizer"])
        model.critic.optimizer.load_state_dict(state["critic_optimizer"])
        if state.get("log_ent_coef") is not None and model.log_ent_coef is not None:
            with torch.no_grad():
                model.log_ent_coef.copy_(state["log_ent_coef"])
        if state.get("ent_coef_optimizer") is not None and model.ent_coef_optimizer is not None:
            model.ent_coef_optimizer.load_state_dict(state["ent_coef_optimizer"])
        with np.load(folder / BUFFER, allow_pickle=False) as arrays:
            buf = model.replay_buffer
            n = int(arrays["rewards"].shape[0])
            if n > buf.buffer_size:
                raise ValueError("replay buffer larger than the model's")
            for name in _BUFFER_ARRAYS:
                getattr(buf, name)[:n] = arrays[name]
        buf.pos, buf.full = int(meta["buffer_pos"]), bool(meta["buffer_full"])
        model.num_timesteps = int(meta["num_timesteps"])
        model._n_updates = int(meta["n_updates"])
        rows = pd.read_csv(folder / EVAL).to_dict("records") if (folder / EVAL).stat().st_size > 1 else []
        restored = Restored(folder, int(meta["seed"]), rows, folder / BEST if (folder / BEST).is_file() else None, dict(meta.get("extra") or {}))
    except Exception as exc:  # noqa: BLE001 - a damaged or crafted file: one line, and nothing of it ran
        raise MissionError(
            f"{where}: the checkpoint cannot be restored ({type(exc).__name__}: {str(exc).splitlines()[0][:120] if str(exc) else ''}); start a new run"
        ) from None
    return restored
