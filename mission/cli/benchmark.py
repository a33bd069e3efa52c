"""``python -m mission.benchmark SCENARIO.yaml [--trials N] [--controllers ha,sac,...] [--seed S] [--out DIR]``.

The paper's alignment experiment: every controller from the same random start points. Writes
``trials.csv`` (one row per trial and controller), ``auc.csv`` (the modified AUC and
alignment-time statistics per controller) and ``roc.png`` (A(t) over 0-60 min), and prints
the AUC table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..controllers.config import CONTROLLER_NAMES
from . import (
    Formatter,
    Parser,
    add_force_option,
    add_limits_option,
    add_set_option,
    apply_flags,
    check_workers,
    claim_out,
    guarded,
    out_dir,
    scenario_with_sets,
    stamp,
)

__all__ = ["main"]


DESCRIPTION = """The paper's alignment experiment: every controller from the same random start points.

Writes trials.csv (one row per trial and controller), auc.csv (the modified AUC and
alignment-time statistics per controller), the modified ROC plot and report.html.

example:
  mission benchmark scenarios/leo.yaml --trials 500 --workers 2
  mission benchmark scenarios/leo.yaml --set benchmark.start.optimum_axial_max_um=0"""


def _parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = Parser(prog=prog or "python -m mission.benchmark", description=DESCRIPTION, formatter_class=Formatter)
    parser.add_argument("scenario", help="scenario YAML, e.g. scenarios/leo.yaml")
    parser.add_argument("--trials", type=int, default=None, help="number of start points (default: the scenario's benchmark.trials)")
    parser.add_argument("--controllers", default=",".join(CONTROLLER_NAMES), help=f"comma-separated, from: {', '.join(CONTROLLER_NAMES)}")
    parser.add_argument("--seed", type=int, default=None, help="seed (default: the scenario's)")
    parser.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--out", default=None, help="output folder (default reports/<scenario>/benchmark-<UTC stamp>)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_set_option(parser)
    add_force_option(parser)
    add_limits_option(parser)
    return parser


@guarded
def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Run the benchmark from the command line."""
    import pandas as pd

    from ..controllers.registry import make_controller, parse_names
    from ..experiment.job import benchmark_job

    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser(prog).parse_args(argv)
    check_workers(args.workers)
    scenario = apply_flags(scenario_with_sets(args.scenario, args.set), {"--trials": ("benchmark.trials", args.trials), "--seed": ("seed", args.seed)})
    trials, seed = scenario.benchmark.trials, scenario.seed
    names = parse_names(args.controllers)
    for name in names:
        make_controller(name, scenario)  # fail fast (a missing model file) before any work
    if not args.no_limits:
        from ..limits import check_benchmark_size

        check_benchmark_size(trials, len(names))
    out = out_dir(args.out, Path("reports") / scenario.folder / f"benchmark-{stamp()}")
    with claim_out(out, "benchmark", args.force, argv, prog or "python -m mission.benchmark", auto=args.out is None) as claim:
        out = claim.path
        # Drawing a million start points takes a while: say what is coming before the bar appears.
        print(
            f"{scenario.name}: {trials} trials x {len(names)} controllers on {max(args.workers, 1)} worker{'s' if args.workers > 1 else ''} ...",
            file=sys.stderr,
            flush=True,
        )
        run = benchmark_job(scenario, names, trials, seed, out, workers=args.workers, progress=not args.quiet, argv=argv)
    from ..reporting.fmt import text_table

    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(text_table(run.auc))
    print(f"{trials} trials x {len(names)} controllers in {run.wall_s:.1f} s; wrote {out}/trials.csv, auc.csv, roc.png")
    return 0
