"""The former ``sac_mission`` trainer's names, kept for old commands and imports: the training is :mod:`.train`'s.

``python -m mission.rl.train_mission SCENARIO [--agent sac_mission] [--steps N] [--seed S] [--out DIR]
[--export PATH] [--resume]`` runs ``mission train SCENARIO --agent sac_mission ...`` (the one
trainer; ``--resume`` continues the run in ``--out``). New commands: ``mission train ... --agent
sac_mission``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..scenario import Scenario
from .agents import evaluate_mission_policy, held_out_sets

__all__ = ["train_mission", "evaluate_mission_policy", "held_out_sets", "main", "as_train_argv"]


def train_mission(
    scenario: Scenario,
    steps: int | None = None,
    seed: int | None = None,
    out: Path | None = None,
    export: Path | None = None,
    argv: Sequence[str] = (),
    resume: bool = False,
) -> dict[str, Any]:
    """:func:`mission.rl.train.train` with ``agent="sac_mission"`` and no progress bar."""
    from .train import train

    return train(scenario, agent="sac_mission", steps=steps, seed=seed, out=out, resume=resume, export=export, progress=False, argv=argv)


def as_train_argv(argv: Sequence[str]) -> list[str]:
    """The ``mission train`` arguments of an old ``python -m mission.rl.train_mission`` command line."""
    args = [a for a in argv if a not in ("--agent=sac_mission",)]
    for i in range(len(args) - 1):
        if args[i] == "--agent" and args[i + 1] == "sac_mission":
            del args[i : i + 2]
            break
    if "--resume" in args:  # the old flag continued the run in --out
        args.remove("--resume")
        out = next((args[i + 1] for i, a in enumerate(args[:-1]) if a == "--out"), None)
        if out is not None:
            j = args.index("--out")
            del args[j : j + 2]
            args += ["--resume", out]
        else:
            args += ["--resume"]  # mission train says what --resume needs
    return [*args, "--agent", "sac_mission"]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the old command line through ``mission train --agent sac_mission``."""
    from ..cli.train import main as train_main

    return train_main(as_train_argv(list(sys.argv[1:] if argv is None else argv)), prog="mission train")


if __name__ == "__main__":
    raise SystemExit(main())
