"""The agents the one trainer (:mod:`.train`) knows: what differs between ``sac`` and ``sac_mission``.

On stable-baselines3's pattern of one base algorithm with per-algorithm overrides, the
training driver is written once and asks an :class:`Agent` only for what is its own:

=======================  =====================================  ===========================================
                         :class:`SACAgent` (``sac``)            :class:`SACMissionAgent` (``sac_mission``)
=======================  =====================================  ===========================================
settings                 ``controllers.sac`` (Table S1)         ``controllers.sac_mission``
environment              ``mission/FiberAlign-v0``              ``mission/FiberAlignMission-v0``
extra callbacks          none                                   the curriculum (difficulty 0 -> 1)
held-out evaluation      the benchmark's starts, drifting and   the benchmark's and the mission set's
                         the paper's fixed case (AUC)
score (best policy)      the mean of the two AUCs               the mean of the two AUCs
policy file's ``mdp``    :data:`~mission.controllers.sac.MDP_KEYS`  :data:`~mission.controllers.mission_mdp.MISSION_MDP_KEYS`
=======================  =====================================  ===========================================

Everything else (the SAC model and its hyper-parameters, ``--sb3-defaults``, TensorBoard,
the progress bar, checkpoints, resume, provenance, export and the result) is the driver's and
the same for both.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np

from .._version import __version__
from ..controllers.drive import run_trial, task_for
from ..controllers.mission_mdp import MISSION_MDP_KEYS, observation_size
from ..controllers.sac import MDP_KEYS, Policy, SACController
from ..controllers.sac_mission import SACMissionController
from ..experiment.trials import draw_trials, fixed_source, run_trials_with, trial_rng
from ..metrics import alignment_stats
from ..reporting.provenance import library_versions
from ..scenario import Scenario
from ..schema import to_plain
from ..source.model import SourceModel
from . import ENV_ID, MISSION_ENV_ID
from .mission_env import KickModel, draw_mission_start

__all__ = ["Agent", "SACAgent", "SACMissionAgent", "AGENTS", "make_agent", "evaluate_policy", "held_out_sets", "evaluate_mission_policy", "POLICY_FORMAT"]

POLICY_FORMAT = "mission SAC actor v1: latent_pi.0, latent_pi.2 (ReLU), mu (tanh squashed)"


class Agent:
    """What one agent brings to the trainer; the base holds what the two share.

    Args:
        scenario: the scenario (its ``controllers.<name>`` section is the agent's settings).
        sb3_defaults: build the SAC model with stable-baselines3's own defaults instead of the section's.

    Attributes:
        name: the agent's name (``--agent``); ``cfg`` its settings section.
        env_id: the gymnasium id it trains on.
    """

    name: ClassVar[str] = ""
    env_id: ClassVar[str] = ""
    mdp_keys: ClassVar[tuple[str, ...]] = ()
    #: what ``score`` (the best-policy criterion) is, for the result and the docs.
    score_is: ClassVar[str] = ""

    def __init__(self, scenario: Scenario, sb3_defaults: bool = False):
        self.scenario = scenario
        self.cfg: Any = getattr(scenario.controllers, self.name)
        self.sb3_defaults = sb3_defaults

    # -- the SAC model ---------------------------------------------------------------------------
    def sb3_kwargs(self) -> dict[str, Any]:
        """The keyword arguments of ``stable_baselines3.SAC`` (none with ``--sb3-defaults``)."""
        if self.sb3_defaults:
            return {}
        c = self.cfg
        return dict(
            batch_size=c.batch_size,
            learning_rate=c.learning_rate,
            gamma=c.gamma,
            buffer_size=c.buffer_size,
            learning_starts=c.learning_starts,
            **self._extra_kwargs(),
            tau=c.tau,
            policy_kwargs=dict(net_arch=[c.hidden_units, c.hidden_units]),
        )

    def _extra_kwargs(self) -> dict[str, Any]:
        return {}

    def hyper(self) -> dict[str, Any]:
        """The settings a checkpoint must have been made with to be resumed (checked by ``--resume``)."""
        kwargs = self.sb3_kwargs()
        net = kwargs.pop("policy_kwargs", {}).get("net_arch")
        return {"agent": self.name, "sb3_defaults": self.sb3_defaults, **kwargs, "net_arch": net}

    # -- the agent's own parts -------------------------------------------------------------------
    def callbacks(self, env: Any) -> list[Any]:
        """Callbacks of this agent alone, run before the evaluation (none by default)."""
        return []

    def prepare_evaluation(self, seed: int) -> None:
        """Draw the held-out sets once (from ``seed``, the run's evaluation seed)."""
        self.eval_seed = seed

    def evaluate(self, policy: Policy, env: Any) -> tuple[dict[str, float], float]:
        """The evaluation row's fields and the score of a deterministic policy on the held-out sets."""
        raise NotImplementedError

    def report(self, row: dict[str, Any], best: float) -> str:
        """The line printed after an evaluation."""
        raise NotImplementedError

    def meta(self, argv: Sequence[str], prog: str, seed: int, steps: int, extra: dict[str, Any]) -> dict[str, Any]:
        """The policy file's description (its ``.json``): the MDP it needs and the command that made it."""
        return {
            "format": POLICY_FORMAT,
            "agent": self.name,
            "observation_size": self.observation_size(),
            "action_size": 3,
            "mdp": {k: getattr(self.cfg, k) for k in self.mdp_keys},
            self.name: to_plain(self.cfg),
            "scenario": self.scenario.name,
            "seed": seed,
            "steps": int(steps),
            "command": " ".join([prog, *argv]),
            "mission_version": __version__,
            # the weights are the same to the bit only with the same libraries (benchmarks/policy_reproduce.py)
            "libraries": library_versions(),
            **extra,
        }

    def observation_size(self) -> int:
        raise NotImplementedError


def evaluate_policy(scenario: Scenario, policy: Policy, cfg: Any, trials: int, seed: int) -> dict[str, float]:
    """The alignment statistics (:func:`mission.metrics.alignment_stats`) of a policy on held-out start points."""
    controller = SACController(policy, cfg)
    z0 = SourceModel.from_config(scenario.source, scenario.bench).coupling.optimum_z_um
    table = run_trials_with(scenario, controller, draw_trials(scenario.benchmark, z0, trials, seed), seed)
    stats = alignment_stats(table["time_to_align_s"].to_numpy(dtype=float), scenario.benchmark.time_limit_s)
    stats.pop("attempts")
    return stats


class SACAgent(Agent):
    """The paper's agent: ``mission/FiberAlign-v0``, scored by the modified AUC on the benchmark's start points."""

    name = "sac"
    env_id = ENV_ID
    mdp_keys = MDP_KEYS
    score_is = "mean of the held-out AUCs on the benchmark start points, drifting and fixed (the paper's case)"

    def _extra_kwargs(self) -> dict[str, Any]:
        return dict(train_freq=self.cfg.train_freq, gradient_steps=self.cfg.gradient_steps)

    def observation_size(self) -> int:
        return 4 * self.cfg.observations

    def evaluate(self, policy: Policy, env: Any) -> tuple[dict[str, float], float]:
        """The held-out AUC on the scenario's own starts (the optimum drifting) and on the paper's fixed case.

        The score is the mean of the two: a policy that learned only where the drifting optimum
        usually is, and lost the paper's own case, is not the best one.
        """
        res = evaluate_policy(self.scenario, policy, self.cfg, self.cfg.eval_trials, self.eval_seed)
        fixed = evaluate_policy(fixed_source(self.scenario), policy, self.cfg, self.cfg.eval_trials, self.eval_seed)
        res.update({f"fixed_{k}": v for k, v in fixed.items()})
        return res, 0.5 * (float(res["auc"]) + float(fixed["auc"]))

    def report(self, row: dict[str, Any], best: float) -> str:
        return (
            f"step {row['steps']}: eval AUC {row['auc']:.4f} drifting, {row['fixed_auc']:.4f} fixed "
            f"(best score {best:.4f}), aligned {row['aligned_fraction']:.2f}/{row['fixed_aligned_fraction']:.2f}"
        )


def held_out_sets(scenario: Scenario, trials: int, seed: int) -> dict[str, list[dict]]:
    """The two held-out sets: ``benchmark`` (its start points) and ``mission`` (difficulty 1), as trial rows."""
    z0 = SourceModel.from_config(scenario.source, scenario.bench).coupling.optimum_z_um
    bench_rows = [dict(r, rate_factor=1.0) for r in draw_trials(scenario.benchmark, z0, trials, seed).to_dict("records")]
    mission_rows, kicks = [], KickModel.of(scenario)
    for i in range(trials):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(7, i)))
        (r, th, z), (dx, dy, dz), rate = draw_mission_start(scenario, 1.0, z0, rng, kicks)
        mission_rows.append(
            {
                "trial": i,
                "start_r_um": r,
                "start_theta_rad": th,
                "start_z_um": z,
                "optimum_dx_um": dx,
                "optimum_dy_um": dy,
                "optimum_dz_um": dz,
                "rate_factor": rate,
            }
        )
    return {"benchmark": bench_rows, "mission": mission_rows}


def evaluate_mission_policy(scenario: Scenario, controller, rows: list[dict], seed: int, success_fraction: float | None = None) -> dict[str, float]:
    """AUC, aligned share and fallback share of a controller on trial rows (with their source-rate factors).

    ``success_fraction``: the share of the peak rate that counts as aligned (default: the benchmark's).
    """
    model = SourceModel.from_config(scenario.source, scenario.bench)
    cfg = scenario.benchmark
    if success_fraction is not None:
        cfg = dataclasses.replace(cfg, success_fraction=success_fraction)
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


class SACMissionAgent(Agent):
    """The mission-grade agent: ``mission/FiberAlignMission-v0`` with its curriculum, scored on two held-out sets.

    The policy alone (``on_stall: stop``, deterministic: no fallback does its work) is scored on
    the benchmark's start points (to the benchmark's 90 %) and on the mission set at difficulty 1
    (to ``train_success_fraction``, the mission's 95 %); the score is the mean of the two AUCs.
    """

    name = "sac_mission"
    env_id = MISSION_ENV_ID
    mdp_keys = MISSION_MDP_KEYS
    score_is = "mean of the policy-alone held-out AUCs (benchmark set to 90 %, mission set to train_success_fraction)"

    def observation_size(self) -> int:
        return observation_size(self.cfg)

    def callbacks(self, env: Any) -> list[Any]:
        from .callbacks import CurriculumCallback

        return [CurriculumCallback(env.unwrapped, self.cfg.curriculum_steps)]

    def prepare_evaluation(self, seed: int) -> None:
        super().prepare_evaluation(seed)
        self.sets = held_out_sets(self.scenario, self.cfg.eval_trials, seed)

    def evaluate(self, policy: Policy, env: Any) -> tuple[dict[str, float], float]:
        ctrl = SACMissionController(policy, dataclasses.replace(self.cfg, on_stall="stop"), self.scenario.controllers.ha)
        fractions = {"benchmark": None, "mission": self.cfg.train_success_fraction}
        res = {k: evaluate_mission_policy(self.scenario, ctrl, rows, self.eval_seed, fractions[k]) for k, rows in self.sets.items()}
        row = {"difficulty": round(env.unwrapped.difficulty, 3), **{f"{k}_{m}": v for k, r in res.items() for m, v in r.items()}}
        return row, 0.5 * (res["benchmark"]["auc"] + res["mission"]["auc"])

    def report(self, row: dict[str, Any], best: float) -> str:
        return (
            f"step {row['steps']}: benchmark AUC {row['benchmark_auc']:.3f}, mission AUC {row['mission_auc']:.3f}, "
            f"fallback {row['benchmark_fallback_fraction']:.2f}/{row['mission_fallback_fraction']:.2f} "
            f"(best score {best:.3f}, {row['wall_s']:.0f} s)"
        )


AGENTS: dict[str, type[Agent]] = {"sac": SACAgent, "sac_mission": SACMissionAgent}


def make_agent(name: str, scenario: Scenario, sb3_defaults: bool = False) -> Agent:
    """The agent called ``name`` (one of :data:`AGENTS`) for ``scenario``."""
    from ..errors import MissionError

    if name not in AGENTS:
        raise MissionError(f"--agent {name!r}: unknown agent; choose from {', '.join(AGENTS)}")
    return AGENTS[name](scenario, sb3_defaults)
