"""``mission train SCENARIO.yaml [--agent sac|sac_mission] [--steps N] [--seed S] [--out DIR] [--resume DIR] [--export PATH]``.

Train an alignment agent (stable-baselines3 SAC): ``sac`` on mission/FiberAlign-v0 with the
paper's Table S1 as defaults, ``sac_mission`` on mission/FiberAlignMission-v0 with its
curriculum (each setting overridable in the scenario's ``controllers.<agent>`` or with
``--set KEY=VALUE``), evaluating on held-out sets as it goes. One driver for both
(:mod:`mission.rl.train`): every option below means the same for every agent.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..scenario import parse_assignments
from . import Formatter, Parser, add_force_option, apply_flags, claim_out, guarded, scenario_with_sets, stamp

__all__ = ["main"]


DESCRIPTION = """Train an alignment agent (stable-baselines3 SAC): sac (the paper's MDP) or sac_mission.

The defaults are the scenario's controllers.<agent> section (for sac, the paper's Table S1).
The held-out score is evaluated every eval_every_steps into DIR/eval.csv, with a checkpoint
(DIR/checkpoint/, written as one unit) each time, so --resume DIR continues a stopped run; the
best policy so far is DIR/policy.safetensors (weights only). Every option holds for both agents.

example:
  mission train scenarios/leo.yaml --steps 150000 --seed 2026 --export models/my_policy.safetensors
  mission train scenarios/smoke.yaml --steps 300 --set learning_rate=1e-3
  mission train scenarios/leo.yaml --agent sac_mission --steps 80000 --seed 2026"""


def _parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = Parser(prog=prog or "python -m mission.train", description=DESCRIPTION, formatter_class=Formatter)
    parser.add_argument("scenario", help="scenario YAML, e.g. scenarios/leo.yaml")
    parser.add_argument("--steps", type=int, default=None, help="total environment steps (default: controllers.<agent>.total_steps)")
    parser.add_argument("--seed", type=int, default=None, help="training seed (default: the scenario's)")
    parser.add_argument("--out", default=None, help="run folder (default reports/<scenario>/train-<UTC stamp>)")
    parser.add_argument("--resume", default=None, metavar="DIR", help="continue the run in DIR from its last checkpoint")
    parser.add_argument("--export", default=None, metavar="PATH", help="also write the best policy to PATH (e.g. models/sac_leo.safetensors)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        help="change a scenario field, e.g. --set benchmark.trials=50; a bare KEY is controllers.<agent>.KEY (e.g. --set gamma=0.9)",
    )
    parser.add_argument("--tensorboard", default=None, metavar="DIR", help="also log the training to TensorBoard in DIR (the 'tensorboard' extra)")
    parser.add_argument(
        "--hyperparams",
        default=None,
        metavar="FILE",
        help="a YAML file of the agent's settings (RL Zoo style: {learning_rate: 3.0e-4, batch_size: 128}), applied before --set",
    )
    parser.add_argument(
        "--agent",
        choices=("sac", "sac_mission"),
        default="sac",
        help="sac: the paper's MDP (controllers.sac); sac_mission: the mission-grade agent "
        "(controllers.sac_mission, FiberAlignMission-v0, with its curriculum)",
    )
    parser.add_argument("--sb3-defaults", action="store_true", help="use stable-baselines3's SAC defaults instead of the agent's settings (for comparison)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar and no line per evaluation")
    add_force_option(parser)
    return parser


def _with_hyperparams(scenario, path: str, section: str):
    """The scenario with the agent's fields from a YAML file (a mapping of field: value), validated like --set."""
    from ..errors import MissionError
    from ..yamlio import read_yaml_file

    data = read_yaml_file(path, "hyperparameter")
    if not isinstance(data, dict):
        raise MissionError(f"--hyperparams {path}: a YAML mapping of {section} fields, e.g. learning_rate: 3.0e-4")
    return scenario.replace(f"--hyperparams {path}", **{f"{section}.{k}": v for k, v in data.items()})


@guarded
def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Train, evaluating and checkpointing as it goes; print a one-line JSON summary."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser(prog).parse_args(argv)
    section = f"controllers.{args.agent}"
    sets = [item if "." in item.split("=", 1)[0] else f"{section}.{item.strip()}" for item in args.set]
    scenario = scenario_with_sets(args.scenario, [])
    if args.hyperparams:  # the file first, then --set on top of it
        scenario = _with_hyperparams(scenario, args.hyperparams, section)
    if sets:
        scenario = scenario.replace("--set", **parse_assignments(sets))
    scenario = apply_flags(scenario, {"--steps": (f"{section}.total_steps", args.steps), "--seed": ("seed", args.seed)})
    from ..rl.train import train  # needs the rl extra; a one-line error without it

    out = Path(args.resume or args.out or Path("reports") / scenario.name / f"train-{stamp()}")
    export = Path(args.export) if args.export else None
    with claim_out(out, "train", args.force, argv, prog or "python -m mission.train", resume=args.resume is not None):
        result = train(
            scenario,
            agent=args.agent,
            out=out,
            resume=args.resume is not None,
            export=export,
            sb3_defaults=args.sb3_defaults,
            progress=not args.quiet,
            tensorboard=Path(args.tensorboard) if args.tensorboard else None,
            argv=argv,
            prog=prog or "python -m mission.train",
        )
    print(_summary(result))
    return 0


def _summary(result: dict) -> str:
    """The training's result as lines a person reads (``steps 150000``, ``best evaluation AUC 0.9123``), not a JSON dict."""
    names = {
        "steps": "steps",
        "best_eval_auc": "best evaluation AUC",
        "best_score": "best evaluation score",
        "best_steps": "best evaluation at step",
        "score": "score is",
        "out": "run folder",
        "export": "policy written to",
    }
    lines = ["training finished:"]
    for key, value in result.items():
        shown = json.dumps(value, default=str) if isinstance(value, (dict, list)) else str(value)
        lines.append(f"  {names.get(key, key.replace('_', ' '))}: {shown}")
    return "\n".join(lines)
