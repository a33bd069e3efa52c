"""Training the SAC alignment agent (what ``python -m mission.train`` calls).

stable-baselines3 SAC on ``mission/FiberAlign-v0`` with the paper's Table S1 as defaults
(every one overridable in the scenario's ``controllers.sac`` or with ``--set KEY=VALUE``).
As it trains it evaluates the deterministic policy's modified AUC on a fixed held-out set
of start points every ``eval_every_steps`` and appends it to ``DIR/eval.csv``; it writes a
checkpoint (weights, optimizer states and the replay buffer as plain arrays; no pickle,
see :mod:`.checkpoint`) at each evaluation, so ``--resume DIR`` continues a
stopped run where it left off. The best policy so far is exported (weights only) to
``DIR/policy.safetensors`` and, with ``--export PATH``, to PATH at the end.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from .._version import __version__
from ..controllers.config import SACConfig
from ..controllers.sac import MDP_KEYS, Policy, SACController
from ..errors import MissionError
from ..experiment.trials import draw_trials, run_trials_with
from ..metrics import alignment_stats
from ..reporting.files import write_csv
from ..reporting.provenance import write_provenance
from ..scenario import Scenario, dump_scenario
from ..schema import to_plain
from ..source.model import SourceModel
from . import ENV_ID
from .checkpoint import load_checkpoint, save_checkpoint

__all__ = ["train", "evaluate_policy", "EVAL_SEED_OFFSET"]

#: Held-out evaluation start points come from seed + this offset (training draws its own).
EVAL_SEED_OFFSET = 1_000_003


def evaluate_policy(scenario: Scenario, policy: Policy, cfg: SACConfig, trials: int, seed: int) -> dict[str, float]:
    """The alignment statistics (:func:`mission.metrics.alignment_stats`) of a policy on held-out start points."""
    controller = SACController(policy, cfg)
    z0 = SourceModel.from_config(scenario.source, scenario.bench).coupling.optimum_z_um
    table = run_trials_with(scenario, controller, draw_trials(scenario.benchmark, z0, trials, seed), seed)
    stats = alignment_stats(table["time_to_align_s"].to_numpy(dtype=float), scenario.benchmark.time_limit_s)
    stats.pop("attempts")
    return stats


def _meta(cfg: SACConfig, scenario: Scenario, argv: Sequence[str], seed: int, steps: int) -> dict[str, Any]:
    return {
        "format": "mission SAC actor v1: latent_pi.0, latent_pi.2 (ReLU), mu (tanh squashed)",
        "observation_size": 4 * cfg.observations, "action_size": 3,
        "mdp": {k: getattr(cfg, k) for k in MDP_KEYS},
        "sac": to_plain(cfg), "scenario": scenario.name, "seed": seed, "steps": int(steps),
        "command": " ".join(["python", "-m", "mission.train", *argv]), "mission_version": __version__,
    }


def train(scenario: Scenario, steps: int | None = None, seed: int | None = None, out: Path | None = None,
          resume: Path | None = None, export: Path | None = None,
          sb3_defaults: bool = False, progress: bool = True, argv: Sequence[str] = (),
          tensorboard: Path | None = None) -> dict[str, Any]:
    """Train SAC on ``mission/FiberAlign-v0``, evaluating, checkpointing and keeping the best policy.

    Args:
        scenario: the scenario (its ``controllers.sac`` and ``benchmark`` sections).
        steps: total environment steps (default ``controllers.sac.total_steps``).
        seed: the training seed (default the scenario's).
        out: the run folder (default ``reports/<scenario>/train``).
        resume: continue the run in this folder from its last checkpoint.
        export: also write the best policy here (weights only, + ``.json`` and ``.train.csv``).
        sb3_defaults: stable-baselines3's SAC defaults instead of Table S1 (for comparison).
        progress: show SB3's progress bar.
        tensorboard: also log the training to this TensorBoard folder (the ``tensorboard`` extra).
        argv: the command line, for provenance.

    Returns:
        ``{"steps", "best_eval_auc", "out"}``.
    """
    try:
        import torch
        from stable_baselines3 import SAC
        from stable_baselines3.common.callbacks import BaseCallback
    except ImportError:
        raise MissionError("training needs the 'rl' extra: pip install torch==2.13.0 && pip install -e '.[rl]'") from None
    import gymnasium as gym

    from . import register

    register()
    argv = list(argv)
    cfg = scenario.controllers.sac
    seed = scenario.seed if seed is None else seed
    total = cfg.total_steps if steps is None else steps
    if total < 1:
        raise MissionError(f"--steps={total}: must be >= 1")
    out = Path(resume or out or Path("reports") / scenario.name / "train")
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)  # small networks: threads cost more than they give on 2 cores

    env = gym.make(ENV_ID, scenario=scenario)
    kwargs: dict[str, Any] = {} if sb3_defaults else dict(
        batch_size=cfg.batch_size, learning_rate=cfg.learning_rate, gamma=cfg.gamma, buffer_size=cfg.buffer_size,
        learning_starts=cfg.learning_starts, train_freq=cfg.train_freq, gradient_steps=cfg.gradient_steps, tau=cfg.tau,
        policy_kwargs=dict(net_arch=[cfg.hidden_units, cfg.hidden_units]),
    )
    hyper = {"sb3_defaults": sb3_defaults, **{k: v for k, v in kwargs.items() if k != "policy_kwargs"},
             "hidden_units": cfg.hidden_units}
    if tensorboard is not None:
        try:
            import tensorboard as _tb  # noqa: F401  (SB3 writes through torch's SummaryWriter, which needs it)
        except ImportError:
            raise MissionError("--tensorboard needs the 'tensorboard' extra: pip install -e '.[tensorboard]'") from None
    model = SAC("MlpPolicy", env, seed=seed, device="cpu", verbose=0,
                tensorboard_log=str(tensorboard) if tensorboard is not None else None, **kwargs)
    if resume:
        seed = load_checkpoint(model, out, hyper)  # weights and arrays only: a crafted folder runs no code
        print(f"resuming {out} at step {model.num_timesteps}", file=sys.stderr)
    else:
        write_provenance(out, dump_scenario(scenario), ["mission.train", *argv], seed)
        (out / "eval.csv").unlink(missing_ok=True)
    eval_seed = seed + EVAL_SEED_OFFSET
    meta = lambda steps: _meta(cfg, scenario, argv, seed, steps)  # noqa: E731
    eval_path = out / "eval.csv"
    best_path = out / "policy.safetensors"

    class Evaluate(BaseCallback):
        """Evaluate the AUC, checkpoint, and keep the best policy, every eval_every_steps."""

        def __init__(self):
            super().__init__()
            self.t0 = time.perf_counter()
            self.start_steps: int | None = None
            rows = pd.read_csv(eval_path).to_dict("records") if eval_path.is_file() else []
            self.rows = rows
            self.best = max((r["auc"] for r in rows), default=-1.0)

        def _on_step(self) -> bool:
            if self.start_steps is None:
                self.start_steps = self.num_timesteps - 1
            if self.num_timesteps % cfg.eval_every_steps == 0 or self.num_timesteps == total:
                self.evaluate()
            return True

        def evaluate(self):
            assert self.start_steps is not None  # set by the first _on_step, which calls this
            assert out is not None and seed is not None  # both set above (narrowing does not reach this method)
            # SB3's BaseAlgorithm type lacks .actor; the model is SAC
            policy = Policy.from_state_dict(self.model.actor.state_dict(), meta(self.num_timesteps))  # type: ignore[attr-defined]
            res = evaluate_policy(scenario, policy, cfg, cfg.eval_trials, eval_seed)
            wall = time.perf_counter() - self.t0
            self.rows.append({"steps": self.num_timesteps, **res, "wall_s": round(wall, 1),
                              "steps_per_s": round((self.num_timesteps - self.start_steps) / max(wall, 1e-9), 1)})
            write_csv(eval_path, pd.DataFrame(self.rows))
            if res["auc"] > self.best:
                self.best = res["auc"]
                policy.save(best_path)
            save_checkpoint(self.model, out, hyper, seed)
            print(f"step {self.num_timesteps}: eval AUC {res['auc']:.4f} (best {self.best:.4f}), "
                  f"aligned {res['aligned_fraction']:.2f}", file=sys.stderr)

    remaining = total - model.num_timesteps
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=Evaluate(), reset_num_timesteps=not resume,
                    progress_bar=progress)
    if not best_path.is_file():
        Policy.from_state_dict(model.actor.state_dict(), meta(model.num_timesteps)).save(best_path)
    if export:
        best = Policy.load(best_path)
        best.save(export)
        write_csv(Path(str(export).removesuffix(".safetensors") + ".train.csv"), pd.read_csv(eval_path))
        print(f"exported {export} (+ .json, .train.csv)", file=sys.stderr)
    return {"steps": int(model.num_timesteps), "best_eval_auc": round(float(pd.read_csv(eval_path)["auc"].max()), 4),
            "out": str(out)}
