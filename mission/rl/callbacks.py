"""The trainer's callbacks, on stable-baselines3's pattern (``EvalCallback``, ``CheckpointCallback``).

Composed by :func:`mission.rl.train.train` under one ``CallbackList``:

* :class:`FingerprintCallback` records the SHA-256 of the actor's weights file at a few
  early steps, so a short run can be checked against a long one's beginning
  (``benchmarks/policy_reproduce.py --steps N``);
* the agent's own (``sac_mission``: :class:`CurriculumCallback`, the training set widening);
* :class:`HeldOutEvalCallback` (SB3's ``EvalCallback``: an ``EventCallback`` whose child runs
  after each evaluation) scores the deterministic policy every ``eval_every_steps`` and at the
  last step, keeps the best, and triggers
* :class:`CheckpointCallback`, which writes the checkpoint as one unit and then the reader's
  copies ``DIR/eval.csv`` and ``DIR/policy.safetensors``.

None of them draws a random number: the training is the same with or without them.
"""

from __future__ import annotations

import functools
import hashlib
import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback, EventCallback

from ..controllers.sac import Policy
from .checkpoint import BEST, EVAL, save_checkpoint, write_errors

__all__ = ["FingerprintCallback", "CurriculumCallback", "HeldOutEvalCallback", "CheckpointCallback", "FINGERPRINT_STEPS", "weights_sha256"]

#: Steps at which the actor's weights SHA-256 is recorded (in the policy's ``.json``).
FINGERPRINT_STEPS = (1000, 3000, 10000)


def weights_sha256(policy: Policy) -> str:
    """The SHA-256 of the weights file :meth:`Policy.save` would write (safetensors, float32), without writing it."""
    import numpy as np
    from safetensors.numpy import save

    tensors = {}
    for k, (w, b) in zip(("latent_pi.0", "latent_pi.2", "mu"), policy.weights):
        tensors[f"{k}.weight"] = np.ascontiguousarray(w, dtype=np.float32)
        tensors[f"{k}.bias"] = np.ascontiguousarray(b, dtype=np.float32)
    return hashlib.sha256(save(tensors)).hexdigest()


def actor_policy(model: Any, meta: dict[str, Any]) -> Policy:
    """The SB3 model's actor as a numpy :class:`Policy`."""
    return Policy.from_state_dict(model.actor.state_dict(), meta)


class FingerprintCallback(BaseCallback):
    """Record ``{step: weights SHA-256}`` at :data:`FINGERPRINT_STEPS` (and the values restored on resume)."""

    def __init__(self, fingerprints: dict[str, str], steps: tuple[int, ...] = FINGERPRINT_STEPS):
        super().__init__()
        self.fingerprints = fingerprints
        self.steps = set(steps)

    def _on_step(self) -> bool:
        if self.num_timesteps in self.steps:
            self.fingerprints[str(self.num_timesteps)] = weights_sha256(actor_policy(self.model, {}))
        return True


class CurriculumCallback(BaseCallback):
    """Widen the training set: the environment's ``difficulty`` rises from 0 to 1 over ``curriculum_steps``."""

    def __init__(self, env: Any, curriculum_steps: int):
        super().__init__()
        self.env = env
        self.curriculum_steps = curriculum_steps

    def _on_step(self) -> bool:
        self.env.difficulty = min(1.0, self.num_timesteps / self.curriculum_steps)
        return True


class HeldOutEvalCallback(EventCallback):
    """Every ``eval_freq`` steps and at ``total`` steps: score the policy, keep the best, run the child callback.

    Args:
        evaluate: ``policy -> (row fields, score)`` (the agent's held-out evaluation).
        make_meta: ``steps -> the policy file's description``.
        report: ``(row, best score) -> the line to print``.
        eval_freq, total: evaluate at multiples of ``eval_freq`` and at ``total``.
        rows: the evaluation table so far (restored on resume); appended to.
        best: the best policy so far (restored on resume) or None.
        callback_after_eval: run after each evaluation (the checkpoint).
        quiet: print nothing.

    Attributes:
        rows, best, best_score: the table, the best policy and its score.
    """

    def __init__(
        self,
        evaluate: Callable[[Policy], tuple[dict[str, Any], float]],
        make_meta: Callable[[int], dict[str, Any]],
        report: Callable[[dict[str, Any], float], str],
        eval_freq: int,
        total: int,
        rows: list[dict[str, Any]],
        best: Policy | None = None,
        callback_after_eval: BaseCallback | None = None,
        quiet: bool = False,
    ):
        super().__init__(callback_after_eval)
        self.evaluate, self.make_meta, self.report = evaluate, make_meta, report
        self.eval_freq, self.total = eval_freq, total
        self.rows = rows
        self.best = best
        self.best_score = max((float(r["score"]) for r in rows), default=-1.0)
        self.quiet = quiet
        self.t0 = time.perf_counter()
        self.start_steps: int | None = None

    def _on_step(self) -> bool:
        if self.start_steps is None:
            self.start_steps = self.num_timesteps - 1
        if self.num_timesteps % self.eval_freq == 0 or self.num_timesteps == self.total:
            self._evaluate()
            return self._on_event()
        return True

    def _evaluate(self) -> None:
        assert self.start_steps is not None  # set by the first _on_step, which calls this
        policy = actor_policy(self.model, self.make_meta(self.num_timesteps))
        t_eval = time.perf_counter()
        fields, score = self.evaluate(policy)
        now = time.perf_counter()
        wall = now - self.t0
        row = {
            "steps": self.num_timesteps,
            **fields,
            "score": score,
            "wall_s": round(wall, 1),
            "eval_s": round(now - t_eval, 1),
            "steps_per_s": round((self.num_timesteps - self.start_steps) / max(wall, 1e-9), 1),
        }
        self.rows.append(row)
        if score > self.best_score:
            self.best_score, self.best = score, policy
        if not self.quiet:
            print(self.report(row, self.best_score), file=sys.stderr, flush=True)


class CheckpointCallback(BaseCallback):
    """After each evaluation: the checkpoint as one unit, then the reader's ``eval.csv`` and ``policy.safetensors``.

    Args:
        out: the run folder.
        hyper: the settings the model was built with.
        seed: the run's training seed.
        extra: ``() -> more counters to keep`` (the fingerprints).
    """

    parent: HeldOutEvalCallback

    def __init__(self, out: Path, hyper: dict[str, Any], seed: int, extra: Callable[[], dict[str, Any]]):
        super().__init__()
        self.out, self.hyper, self.seed, self.extra = Path(out), hyper, seed, extra

    def _on_step(self) -> bool:
        ev = self.parent
        folder = save_checkpoint(self.model, self.out, self.hyper, self.seed, ev.rows, ev.best, self.extra())
        publish(folder, self.out)
        return True


def publish(folder: Path, out: Path) -> None:
    """Copy the checkpoint's evaluation table and best policy beside it, for the reader (each atomically)."""
    from ..files import atomic_write

    with write_errors(out, "the evaluation table or the best policy"):
        atomic_write(out / EVAL, functools.partial(_copy, folder / EVAL))
        for name in (BEST, BEST + ".json"):
            source = folder / name
            if source.is_file():
                atomic_write(out / name, functools.partial(_copy, source))


def _copy(source: Path, target: Path) -> None:
    shutil.copyfile(source, target)
