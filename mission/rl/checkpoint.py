"""Training checkpoints that resume without unpickling anything.

stable-baselines3's own ``SAC.save`` / ``save_replay_buffer`` write cloudpickle and pickle:
loading a crafted folder would run its code. Here a checkpoint is three plain files:

* ``checkpoint.pt``: every tensor of the model (policy, critics, targets, entropy coefficient)
  and the optimizers' states, written with ``torch.save`` and read back with
  ``torch.load(weights_only=True)``, which builds tensors and plain containers only;
* ``replay_buffer.npz``: the replay buffer's arrays, read with ``numpy.load(allow_pickle=False)``;
* ``checkpoint.json``: the counters (steps, gradient updates, buffer position) and the
  hyper-parameters the model was built with, checked against the resuming command's.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MissionError
from ..reporting.files import atomic_write, write_text

__all__ = ["save_checkpoint", "load_checkpoint", "CHECKPOINT", "BUFFER", "META"]

CHECKPOINT, BUFFER, META = "checkpoint.pt", "replay_buffer.npz", "checkpoint.json"
_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def save_checkpoint(model: Any, folder: Path, hyper: dict[str, Any], seed: int) -> None:
    """Write the model's tensors, optimizer states, replay buffer and counters into ``folder``."""
    import torch

    state = {
        "policy": model.policy.state_dict(),
        "actor_optimizer": model.actor.optimizer.state_dict(),
        "critic_optimizer": model.critic.optimizer.state_dict(),
        "log_ent_coef": model.log_ent_coef.detach().clone() if model.log_ent_coef is not None else None,
        "ent_coef_optimizer": model.ent_coef_optimizer.state_dict() if model.ent_coef_optimizer is not None else None,
    }
    atomic_write(folder / CHECKPOINT, lambda p: torch.save(state, p))
    buf = model.replay_buffer
    upto = buf.buffer_size if buf.full else buf.pos
    arrays = {name: getattr(buf, name)[:upto] for name in _BUFFER_ARRAYS}

    def write_npz(p: Path) -> None:
        with open(p, "wb") as f:
            np.savez(f, **arrays)

    atomic_write(folder / BUFFER, write_npz)
    write_text(folder / META, json.dumps({
        "format": "mission SAC checkpoint v1 (torch weights_only + npz; no pickle)",
        "num_timesteps": int(model.num_timesteps), "n_updates": int(model._n_updates),
        "buffer_pos": int(buf.pos), "buffer_full": bool(buf.full), "buffer_size": int(buf.buffer_size),
        "hyper": hyper, "seed": int(seed),
    }, indent=2, sort_keys=True) + "\n")


def load_checkpoint(model: Any, folder: Path, hyper: dict[str, Any]) -> int:
    """Restore a freshly built model from ``folder`` (built with the same ``hyper``); nothing is unpickled.

    Returns:
        the run's training seed (its held-out evaluation set follows from it).

    Raises:
        MissionError: a missing, damaged or foreign checkpoint, or different hyper-parameters.
    """
    import torch

    where = f"--resume {folder}"
    try:
        meta = json.loads((folder / META).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MissionError(f"{where}: no {META} there; start a run with --out {folder} first") from None
    except (OSError, ValueError) as exc:
        raise MissionError(f"{where}: {META} is not readable ({type(exc).__name__}); start a new run") from None
    if not isinstance(meta, dict) or meta.get("hyper") != json.loads(json.dumps(hyper)):
        theirs = meta.get("hyper") if isinstance(meta, dict) else None
        diff = sorted(k for k in set(hyper) | set(theirs or {}) if (theirs or {}).get(k) != hyper.get(k))
        raise MissionError(f"{where}: the checkpoint was trained with other settings ({', '.join(diff[:4]) or 'format'}); "
                           "resume with the same scenario and --set options")
    try:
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
        seed = int(meta["seed"])
    except FileNotFoundError as exc:
        raise MissionError(f"{where}: {Path(exc.filename or '?').name} is missing; start a new run") from None
    except Exception as exc:  # noqa: BLE001 - a damaged or crafted file: one line, and nothing of it ran
        raise MissionError(f"{where}: the checkpoint cannot be restored ({type(exc).__name__}: "
                           f"{str(exc).splitlines()[0][:120] if str(exc) else ''}); start a new run") from None
    return seed
