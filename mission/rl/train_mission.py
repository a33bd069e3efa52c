"""Training ``sac_mission`` (stable-baselines3 SAC on ``mission/FiberAlignMission-v0``), with its curriculum.

``python -m mission.rl.train_mission scenarios/leo.yaml --steps 100000 --out DIR --export PATH [--resume]``

The settings are the scenario's ``controllers.sac_mission`` (Table S1 where it has a value).
The training set widens linearly from the benchmark's distribution (difficulty 0) to the
mission set (difficulty 1) over ``curriculum_steps``. Every ``eval_every_steps`` the whole
controller (policy + fallback, deterministic) is scored on two fixed held-out sets: the
benchmark's start points and the mission set at difficulty 1; both AUCs, the share of
attempts that fell back, and the throughput go to ``DIR/eval.csv``. The policy with the best
mean of the two AUCs is kept (``DIR/policy.safetensors``, weights only) and exported with
``--export`` (+ ``.json`` with the command and steps, + ``.train.csv``, the training curve).
Each evaluation also writes a checkpoint (model + replay buffer), so ``--resume`` continues a
stopped run in ``DIR`` up to ``--steps`` in all.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .._version import __version__
from ..controllers.drive import run_trial, task_for
from ..controllers.mission_mdp import MISSION_MDP_KEYS, observation_size
from ..controllers.sac import Policy
from ..controllers.sac_mission import SACMissionController
from ..errors import MissionError
from ..experiment.trials import draw_trials, trial_rng
from ..metrics import alignment_stats
from ..scenario import Scenario, load_scenario
from ..schema import to_plain
from ..source.model import SourceModel
from .mission_env import KickModel, draw_mission_start
from .train import EVAL_SEED_OFFSET

__all__ = ["train_mission", "evaluate_mission_policy", "held_out_sets", "main"]


def held_out_sets(scenario: Scenario, trials: int, seed: int) -> dict[str, list[dict]]:
    """The two held-out sets: ``benchmark`` (its start points) and ``mission`` (difficulty 1), as trial rows."""
    z0 = SourceModel.from_config(scenario.source, scenario.bench).coupling.optimum_z_um
    bench_rows = [dict(r, rate_factor=1.0) for r in draw_trials(scenario.benchmark, z0, trials, seed).to_dict("records")]
    mission_rows, kicks = [], KickModel.of(scenario)
    for i in range(trials):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(7, i)))
        (r, th, z), (dx, dy, dz), rate = draw_mission_start(scenario, 1.0, z0, rng, kicks)
        mission_rows.append({"trial": i, "start_r_um": r, "start_theta_rad": th, "start_z_um": z,
                             "optimum_dx_um": dx, "optimum_dy_um": dy, "optimum_dz_um": dz, "rate_factor": rate})
    return {"benchmark": bench_rows, "mission": mission_rows}


def evaluate_mission_policy(scenario: Scenario, controller, rows: list[dict], seed: int) -> dict[str, float]:
    """AUC, aligned share and fallback share of a controller on trial rows (with their source-rate factors)."""
    model = SourceModel.from_config(scenario.source, scenario.bench)
    cfg = scenario.benchmark
    temp = model.benchmark_temperature_C(cfg)
    times, fallbacks = [], []
    for row in rows:
        bench = model.bench(temp)
        bench.source_rate_hz *= row["rate_factor"]
        bench.optimum_offset_um = (row["optimum_dx_um"], row["optimum_dy_um"], row["optimum_dz_um"])
        bench.position = bench.stage.clip(row["start_r_um"], row["start_theta_rad"], row["start_z_um"])
        res = run_trial(controller, bench, task_for(bench, cfg), trial_rng(seed, row["trial"], controller.name))
        times.append(res.time_to_align_s if res.aligned else np.nan)
        fallbacks.append(bool(res.extra.get("fallback", False)))
    stats = alignment_stats(np.asarray(times, dtype=float), cfg.time_limit_s)
    return {"auc": stats["auc"], "aligned_fraction": stats["aligned_fraction"], "fallback_fraction": float(np.mean(fallbacks))}


def _meta(scenario: Scenario, argv: Sequence[str], seed: int, steps: int) -> dict[str, Any]:
    cfg = scenario.controllers.sac_mission
    return {
        "format": "mission SAC actor v1: latent_pi.0, latent_pi.2 (ReLU), mu (tanh squashed)", "agent": "sac_mission",
        "observation_size": observation_size(cfg), "action_size": 3, "mdp": {k: getattr(cfg, k) for k in MISSION_MDP_KEYS},
        "sac_mission": to_plain(cfg), "scenario": scenario.name, "seed": seed, "steps": int(steps),
        "command": " ".join(["python", "-m", "mission.rl.train_mission", *argv]), "mission_version": __version__,
    }


def train_mission(scenario: Scenario, steps: int | None = None, seed: int | None = None, out: Path | None = None,
                  export: Path | None = None, argv: Sequence[str] = (), resume: bool = False) -> dict[str, Any]:
    """Train ``sac_mission``; returns ``{"steps", "best_score", "out"}`` (see the module docstring)."""
    try:
        import torch
        from stable_baselines3 import SAC
        from stable_baselines3.common.callbacks import BaseCallback
    except ImportError:
        raise MissionError("training needs the 'rl' extra: pip install torch==2.13.0 && pip install -e '.[rl]'") from None
    import gymnasium as gym

    from . import MISSION_ENV_ID, register
    from .checkpoint import load_checkpoint, save_checkpoint

    register()
    cfg = scenario.controllers.sac_mission
    seed_: int = scenario.seed if seed is None else seed
    total: int = cfg.total_steps if steps is None else steps
    out_: Path = Path(out or Path("reports") / scenario.name / "train_mission")
    out_.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)
    env = gym.make(MISSION_ENV_ID, scenario=scenario)
    raw: Any = env.unwrapped
    eval_path, best_path = out_ / "eval.csv", out_ / "policy.safetensors"
    kwargs: dict[str, Any] = dict(batch_size=cfg.batch_size, learning_rate=cfg.learning_rate, gamma=cfg.gamma,
                                  buffer_size=cfg.buffer_size, learning_starts=cfg.learning_starts, tau=cfg.tau)
    hyper = {"agent": "sac_mission", **kwargs, "hidden_units": cfg.hidden_units}
    model: Any = SAC("MlpPolicy", env, seed=seed_, device="cpu", verbose=0,
                     policy_kwargs=dict(net_arch=[cfg.hidden_units, cfg.hidden_units]), **kwargs)
    if resume:
        seed_ = load_checkpoint(model, out_, hyper)  # tensors and arrays only: a crafted folder runs no code
        print(f"resuming {out_} at step {model.num_timesteps}", file=sys.stderr)
    else:
        eval_path.unlink(missing_ok=True)
    sets = held_out_sets(scenario, cfg.eval_trials, seed_ + EVAL_SEED_OFFSET)

    class Curriculum(BaseCallback):
        """Widen the training set, evaluate, keep the best policy."""

        def __init__(self):
            super().__init__()
            self.t0 = time.perf_counter()
            self.rows = pd.read_csv(eval_path).to_dict("records") if eval_path.is_file() else []
            self.best = max((0.5 * (r["benchmark_auc"] + r["mission_auc"]) for r in self.rows), default=-1.0)

        def _on_step(self) -> bool:
            raw.difficulty = min(1.0, self.num_timesteps / cfg.curriculum_steps)
            if self.num_timesteps % cfg.eval_every_steps == 0 or self.num_timesteps == total:
                self.evaluate()
            return True

        def evaluate(self):
            policy = Policy.from_state_dict(model.actor.state_dict(), _meta(scenario, argv, seed_, self.num_timesteps))
            ctrl = SACMissionController(policy, cfg, scenario.controllers.ha)
            t_eval = time.perf_counter()
            res = {k: evaluate_mission_policy(scenario, ctrl, rows, seed_ + EVAL_SEED_OFFSET) for k, rows in sets.items()}
            wall = time.perf_counter() - self.t0
            row = {"steps": self.num_timesteps, "difficulty": round(raw.difficulty, 3),
                   **{f"{k}_{m}": v for k, r in res.items() for m, v in r.items()},
                   "wall_s": round(wall, 1), "eval_s": round(time.perf_counter() - t_eval, 1)}
            score = 0.5 * (res["benchmark"]["auc"] + res["mission"]["auc"])
            self.rows.append(row)
            pd.DataFrame(self.rows).to_csv(eval_path, index=False)
            if score > self.best:
                self.best = score
                policy.save(best_path)
            save_checkpoint(model, out_, hyper, seed_)
            print(f"step {self.num_timesteps}: benchmark AUC {res['benchmark']['auc']:.3f}, mission AUC "
                  f"{res['mission']['auc']:.3f}, fallback {res['benchmark']['fallback_fraction']:.2f}/"
                  f"{res['mission']['fallback_fraction']:.2f} (best score {self.best:.3f}, {wall:.0f} s)",
                  file=sys.stderr, flush=True)

    callback = Curriculum()
    if total > model.num_timesteps:
        model.learn(total_timesteps=total - model.num_timesteps, callback=callback, progress_bar=False,
                    reset_num_timesteps=not resume)
    if export:
        best = Policy.load(best_path)
        best.save(export)
        pd.read_csv(eval_path).to_csv(Path(str(export).removesuffix(".safetensors") + ".train.csv"), index=False)
        print(f"exported {export} (+ .json, .train.csv)", file=sys.stderr)
    return {"steps": int(model.num_timesteps), "best_score": round(callback.best, 4), "out": str(out_)}


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m mission.rl.train_mission SCENARIO [--steps N] [--seed S] [--out DIR] [--export PATH]``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(prog="python -m mission.rl.train_mission", description=__doc__.splitlines()[0])
    p.add_argument("scenario")
    p.add_argument("--steps", type=int, default=None)
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--export", type=Path, default=None)
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    a = p.parse_args(argv)
    try:
        if a.steps is not None and a.steps < 1:
            raise MissionError(f"--steps={a.steps}: must be >= 1")
        res = train_mission(load_scenario(a.scenario), a.steps, a.seed, a.out, a.export, argv, a.resume)
    except MissionError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(res)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
