"""The one training driver (what ``mission train`` calls), for every agent of :mod:`.agents`.

stable-baselines3 SAC on the agent's environment (``sac``: ``mission/FiberAlign-v0`` with the
paper's Table S1 as defaults; ``sac_mission``: ``mission/FiberAlignMission-v0`` with its
curriculum), every setting overridable in the scenario's ``controllers.<agent>`` or with
``--set KEY=VALUE``. As it trains it scores the deterministic policy on the agent's fixed
held-out sets every ``eval_every_steps`` (and at the last step) into ``DIR/eval.csv`` and
writes a checkpoint as one unit (weights, optimizer states, the replay buffer as plain arrays,
the evaluation table and the best policy; no pickle, see :mod:`.checkpoint`), so
``--resume DIR`` continues a stopped run where its last checkpoint left it. The best policy so
far is ``DIR/policy.safetensors`` (weights only) and, with ``--export PATH``, PATH at the end
(+ ``.json`` with the command that made it, + ``.train.csv``, the evaluation table).

Every option is the driver's and means the same for every agent: ``sb3_defaults``,
``tensorboard``, ``progress``, ``resume``, ``export``; the result has the same keys.
"""

from __future__ import annotations

import hashlib
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import MissionError
from ..scenario import Scenario, dump_scenario
from .agents import AGENTS, Agent, evaluate_policy, make_agent
from .checkpoint import BEST, EVAL, load_checkpoint, verify_checkpoint, write_errors

__all__ = ["train", "evaluate_policy", "EVAL_SEED_OFFSET", "AGENTS"]

#: Held-out evaluation start points come from seed + this offset (training draws its own).
EVAL_SEED_OFFSET = 1_000_003
RL_EXTRA = "training needs the 'rl' extra: pip install torch==2.13.0 && pip install -e '.[rl]'"


def _check_tensorboard(tensorboard: Path | None) -> None:
    if tensorboard is not None:
        try:
            import tensorboard as _tb  # noqa: F401  (SB3 writes through torch's SummaryWriter, which needs it)
        except ImportError:
            raise MissionError("--tensorboard needs the 'tensorboard' extra: pip install -e '.[tensorboard]'") from None


def train(
    scenario: Scenario,
    agent: str = "sac",
    steps: int | None = None,
    seed: int | None = None,
    out: Path | None = None,
    resume: bool = False,
    export: Path | None = None,
    sb3_defaults: bool = False,
    progress: bool = True,
    tensorboard: Path | None = None,
    argv: Sequence[str] = (),
    prog: str = "mission train",
) -> dict[str, Any]:
    """Train ``agent`` on ``scenario``: evaluate, checkpoint (one unit), keep and export the best policy.

    Args:
        scenario: the scenario (its ``controllers.<agent>`` and ``benchmark`` sections).
        agent: ``sac`` or ``sac_mission`` (:data:`AGENTS`).
        steps: total environment steps (default ``controllers.<agent>.total_steps``).
        seed: the training seed (default the scenario's).
        out: the run folder (default ``reports/<scenario>/train``).
        resume: continue the run in ``out`` from its last complete checkpoint.
        export: also write the best policy here (weights only, + ``.json`` and ``.train.csv``).
        sb3_defaults: stable-baselines3's SAC defaults instead of the section's (for comparison).
        progress: show SB3's progress bar and a line per evaluation (False: ``--quiet``).
        tensorboard: also log the training to this TensorBoard folder (the ``tensorboard`` extra).
        argv, prog: the command line as typed, recorded in the policy's ``.json`` and ``provenance.json``.

    Returns:
        ``{"agent", "steps", "best_score", "best_steps", "score", "out", "export"}`` (``score``
        says what the score is: the AUC for ``sac``, the mean of two AUCs for ``sac_mission``).

    Raises:
        MissionError: bad options, a torn or foreign checkpoint, a failed write: one line.
    """
    ag: Agent = make_agent(agent, scenario, sb3_defaults)
    out_ = Path(out or Path("reports") / scenario.name / "train")
    if resume:  # a torn, foreign or crafted checkpoint is refused before the RL stack is even loaded
        verify_checkpoint(out_, ag.hyper())
    SAC, gym = _rl_stack()
    cfg = ag.cfg
    argv = list(argv)
    seed_: int = scenario.seed if seed is None else seed
    total: int = cfg.total_steps if steps is None else steps
    if total < 1:
        raise MissionError(f"--steps={total}: must be >= 1")
    _check_tensorboard(tensorboard)
    with write_errors(out_, "the run folder"):
        out_.mkdir(parents=True, exist_ok=True)
    env = gym.make(ag.env_id, scenario=scenario)
    hyper = ag.hyper()
    model: Any = SAC(
        "MlpPolicy", env, seed=seed_, device="cpu", verbose=0, tensorboard_log=str(tensorboard) if tensorboard is not None else None, **ag.sb3_kwargs()
    )
    fingerprints: dict[str, str] = {}
    scenario_yaml = dump_scenario(scenario)
    if resume:
        seed_, rows, best = _resume(model, out_, hyper, fingerprints)
    else:
        rows, best = [], None
        _start(out_, scenario_yaml, [*prog.removeprefix("python -m ").split(), *argv], seed_, ag.name)
    ag.prepare_evaluation(seed_ + EVAL_SEED_OFFSET)
    extra = {
        "scenario_sha256": hashlib.sha256(scenario_yaml.encode()).hexdigest(),
        "weights_sha256_at_step": fingerprints,
        **({"resumed": True} if resume else {}),
    }
    make_meta = lambda n: ag.meta(argv, prog, seed_, n, extra)  # noqa: E731
    evaluation, callbacks = _callbacks(ag, env, make_meta, total, rows, best, out_, seed_, fingerprints, progress)
    if total > model.num_timesteps:
        model.learn(total_timesteps=total - model.num_timesteps, callback=callbacks, progress_bar=progress, reset_num_timesteps=not resume)
    return _finish(model, evaluation, make_meta, ag, out_, export)


def _rl_stack():
    """stable-baselines3's ``SAC`` and gymnasium, the environments registered (the ``rl`` extra; one line when missing)."""
    try:
        import torch
        from stable_baselines3 import SAC
    except ImportError:
        raise MissionError(RL_EXTRA) from None
    import gymnasium as gym

    from . import register

    register()
    torch.set_num_threads(1)  # small networks: threads cost more than they give on 2 cores
    return SAC, gym


def _callbacks(ag: Agent, env, make_meta, total: int, rows: list, best, out: Path, seed: int, fingerprints: dict[str, str], progress: bool):
    """The held-out evaluation (with its checkpoint) and the run's :class:`CallbackList`."""
    from stable_baselines3.common.callbacks import CallbackList

    from .callbacks import CheckpointCallback, FingerprintCallback, HeldOutEvalCallback

    evaluation = HeldOutEvalCallback(
        lambda policy: ag.evaluate(policy, env),
        make_meta,
        ag.report,
        ag.cfg.eval_every_steps,
        total,
        rows,
        best,
        CheckpointCallback(out, ag.hyper(), seed, lambda: {"fingerprints": fingerprints}),
        quiet=not progress,
    )
    return evaluation, CallbackList([FingerprintCallback(fingerprints), *ag.callbacks(env), evaluation])


def _start(out: Path, scenario_yaml: str, command: list[str], seed: int, agent: str) -> None:
    """A fresh run: its provenance, and no evaluation table of an earlier run in the folder."""
    from ..reporting.provenance import write_provenance

    write_provenance(out, scenario_yaml, command, seed, agent=agent)
    (out / EVAL).unlink(missing_ok=True)


def _finish(model, evaluation, make_meta, ag: Agent, out: Path, export: Path | None) -> dict[str, Any]:
    """The best policy kept (the last one when no evaluation ran) and exported; :func:`train`'s result."""
    from .callbacks import actor_policy

    best_path = out / BEST
    if evaluation.best is None and not best_path.is_file():  # no evaluation ran (nothing left to train)
        with write_errors(best_path, "the policy"):
            actor_policy(model, make_meta(model.num_timesteps)).save(best_path)
    if export:
        _export(out, Path(export))
    return {
        "agent": ag.name,
        "steps": int(model.num_timesteps),
        "best_score": round(float(evaluation.best_score), 4),
        "best_steps": int((evaluation.best or _load(best_path)).meta.get("steps", model.num_timesteps)),
        "score": ag.score_is,
        "out": str(out),
        "export": str(export) if export else None,
    }


def _resume(model, out: Path, hyper: dict, fingerprints: dict[str, str]) -> tuple[int, list[dict[str, Any]], Any]:
    """Restore ``model`` from the run folder's last checkpoint: the seed, the evaluation rows, the best policy so far.

    ``fingerprints`` takes the checkpoint's weight fingerprints; the reader's copies are published again.
    """
    from .callbacks import publish

    restored = load_checkpoint(model, out, hyper)  # tensors and arrays only: a crafted folder runs no code
    fingerprints.update(restored.extra.get("fingerprints", {}))
    best = _load(restored.best_path) if restored.best_path is not None else None
    publish(restored.folder, out)  # the reader's copies as of the checkpoint (a kill may have left newer ones)
    print(f"resuming {out} at step {model.num_timesteps}", file=sys.stderr)
    return restored.seed, restored.rows, best


def _load(path: Path):
    from ..controllers.sac import Policy

    return Policy.load(path)


def _export(out: Path, export: Path) -> None:
    """The run's best policy to ``export`` (+ ``.json``), its evaluation table to ``<export>.train.csv``."""
    import shutil

    from ..files import atomic_write

    best = _load(out / BEST)
    table = Path(str(export).removesuffix(".safetensors") + ".train.csv")
    with write_errors(export, "the exported policy"):
        best.save(export)
        if (out / EVAL).is_file():
            atomic_write(table, lambda p: shutil.copyfile(out / EVAL, p))
    print(f"exported {export} (+ .json, .train.csv)", file=sys.stderr)
