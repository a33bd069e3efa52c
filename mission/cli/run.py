"""Run the mission: ``python -m mission.run SCENARIO.yaml [--controllers ha,sac] [--orbits N] [--seed S] [--out DIR]``.

Each controller flies the same mission (orbit, temperatures, vibration): the monitor asks for
recalibrations, the scheduler grants windows within the budgets, the controller re-aligns
the fibre. Writes ``summary.csv`` (one row per controller), ``recalibrations.csv``,
``timeline.parquet``, timeline and ROC plots and a self-contained ``report.html`` to DIR
(default ``reports/<scenario>/<UTC stamp>/``), with the resolved scenario and the command.
Each controller's results are written as soon as it finishes, so an interrupted run keeps
what it finished.

Sweeps: with ``--seeds``, ``--workers``, ``--scheduler``, ``--chunk-orbits`` or ``--resume``
(or a ``sweep:`` section with a grid or several seeds in the scenario) the run becomes a sweep
(:mod:`mission.sweep`): variants x controllers x seeds x segments of ``--chunk-orbits`` orbits,
each an independent task, run on a local process pool (``--workers``, default the CPU count) or
a Dask cluster (``--scheduler tcp://HOST:8786``, default ``$DASK_SCHEDULER_ADDRESS``), streamed
to ``DIR/parts/`` as they finish; ``--resume DIR`` runs only the tasks missing there.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import MissionError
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


def _controllers(arg: str | None, scenario) -> list[str]:
    from ..controllers.registry import check_names, make_controller, parse_names

    names = parse_names(arg) if arg is not None else check_names(scenario.mission.controllers, "mission.controllers")
    scenario.check_windows(names)  # the windows must fit a step of the controllers that fly, not only the YAML's
    for name in names:
        make_controller(name, scenario)  # fail fast on a missing model before any work
    return names


DESCRIPTION = """Fly the mission: each controller flies the same orbit, temperatures and vibrations.

The monitor asks for recalibrations, the scheduler grants windows within the power and time
budgets, the controller re-aligns the fibre. Writes summary.csv, recalibrations.csv,
timeline.parquet, figures and report.html to --out (default reports/<scenario>/<UTC stamp>/);
each controller's tables are written as soon as it finishes.

Any sweep option (or a sweep: section with a grid or several seeds) makes it a sweep over
variants x seeds x controllers, each task one continuous mission of --orbits (or, with
--chunk-orbits C, independent segments of C orbits), on a local process pool or a Dask
cluster, streamed to DIR/parts/ as tasks finish; --resume DIR runs only the tasks missing there.

example:
  mission run scenarios/leo.yaml
  mission run scenarios/leo.yaml --controllers ha,model --orbits 150 --set thermal.oven.setpoint_C=30
  mission run scenarios/leo.yaml --orbits 150 --seeds 3 --workers 2"""


def _parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = Parser(prog=prog or "python -m mission.run", description=DESCRIPTION, formatter_class=Formatter)
    parser.add_argument("scenario", nargs="?", help="scenario YAML, e.g. scenarios/leo.yaml (optional with --resume)")
    parser.add_argument("--controllers", default=None, help="comma-separated (default: the scenario's mission.controllers)")
    parser.add_argument("--orbits", type=float, default=None, help="orbits to simulate (default: mission.orbits)")
    parser.add_argument("--seed", type=int, default=None, help="seed (default: the scenario's); a sweep's base seed")
    parser.add_argument("--out", default=None, help="output folder (default reports/<scenario>/<UTC stamp>/)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep = parser.add_argument_group("sweeps (any of these makes the run a sweep; see mission.sweep)")
    sweep.add_argument("--seeds", type=int, default=None, help="independent seeds (replicates) per variant and controller (default: sweep.seeds)")
    sweep.add_argument(
        "--chunk-orbits",
        type=float,
        default=None,
        help="cut each mission into independent segments of this many orbits, each from the initial state (default: sweep.chunk_orbits; none: continuous)",
    )
    sweep.add_argument("--workers", type=int, default=None, help="local worker processes (default: the CPU count; 0: in this process)")
    sweep.add_argument(
        "--scheduler", default=None, help="Dask scheduler address, e.g. tcp://10.0.0.5:8786 (default: $DASK_SCHEDULER_ADDRESS; 'local' forces the local pool)"
    )
    sweep.add_argument("--resume", default=None, metavar="DIR", help="continue the sweep in DIR: run only its missing tasks")
    sweep.add_argument(
        "--cluster-timeout-s", type=float, default=None, help="deadline of each network step with a Dask cluster: connect, handshake, heartbeat (default 10)"
    )
    sweep.add_argument("--task-timeout-s", type=float, default=None, help="the longest one task may be out on a Dask cluster (default 3600)")
    add_set_option(parser)
    add_force_option(parser)
    add_limits_option(parser)
    return parser


def _check_size(args, scenario, orbits: float, controllers: int, seeds: int = 1, chunk: float | None = None) -> None:
    """The work's size against :mod:`mission.limits` (unless --no-limits), before anything runs."""
    import math

    from ..limits import check_mission_size, check_sweep_size
    from ..orbit.config import orbit_period_estimate_s

    if args.no_limits:
        return
    segments = math.ceil(orbits / chunk - 1e-9) if chunk else 1
    check_sweep_size([len(a.values) for a in scenario.sweep.grid], seeds, segments, controllers)
    check_mission_size(
        min(orbits, chunk) if chunk else orbits,
        orbit_period_estimate_s(scenario.orbit),
        scenario.mission.step_s,
        "--chunk-orbits" if chunk else "mission.orbits",
    )


@guarded
def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Run the mission for each controller and write the report (or run a sweep)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser(prog).parse_args(argv)
    args.prog = prog or "python -m mission.run"
    if args.scenario is None and args.resume is None:
        raise MissionError(f"give a scenario file, e.g. {args.prog} scenarios/leo.yaml (or --resume DIR)")
    if args.resume is not None:
        return _sweep(args, argv)
    scenario = scenario_with_sets(args.scenario, args.set)
    sweep_options = (args.seeds, args.chunk_orbits, args.workers, args.scheduler)
    if any(v is not None for v in sweep_options) or scenario.sweep.active:
        return _sweep(args, argv, scenario)
    return _single(args, argv, scenario)


def _single(args, argv: list[str], scenario) -> int:
    """One run per controller of the same mission (the command without sweep options)."""
    import pandas as pd
    from tqdm import tqdm  # (tqdm.auto's notebook check costs ~0.1 s; a command runs in a terminal)

    from ..engine.job import mission_job

    scenario = apply_flags(scenario, {"--orbits": ("mission.orbits", args.orbits), "--seed": ("seed", args.seed)})
    orbits, seed = scenario.mission.orbits, scenario.seed
    names = _controllers(args.controllers, scenario)
    _check_size(args, scenario, orbits, len(names))
    out = out_dir(args.out, Path("reports") / scenario.folder / stamp())
    claim = claim_out(out, "run", args.force, argv, args.prog, auto=args.out is None)
    out = claim.path
    if not args.quiet:
        print(f"{scenario.name}: propagating {orbits:g} orbits ...", file=sys.stderr)
    bar = tqdm(total=len(names) * orbits, unit="orbit", desc="mission", disable=args.quiet, file=sys.stderr)
    try:
        run = mission_job(scenario, names, seed, orbits, out, argv, progress=bar.update, on_start=bar.set_postfix_str)
        claim.finish()
    finally:
        bar.close()
        claim.release()
    summary = pd.read_csv(out / "summary.csv")
    cols = [
        "controller",
        "recalibrations",
        "aligned_fraction",
        "alignment_auc",
        "median_time_to_align_s",
        "uptime",
        "pass_uptime",
        "secure_bits_per_day",
        "alignment_energy_Wh",
        "heater_energy_Wh",
        "min_state_of_charge",
    ]
    if "handed_on_fraction" in summary and summary["handed_on_fraction"].notna().any():
        cols.insert(3, "handed_on_fraction")  # sac_mission: the share its policy handed on
    from ..reporting.fmt import text_table

    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(text_table(summary[[c for c in cols if c in summary.columns]]))
    period = run.orbit.period_s
    speed = ", ".join(f"{n}: {orbits * period / 86400 / w:.3g} sim-days/s" for n, w in run.wall_s.items())
    print(f"{orbits:g} orbits x {len(names)} controllers in {run.total_s:.1f} s ({speed}); report: {out}/report.html")
    return 0


def _sweep_target(args, scenario):
    """The sweep's scenario, folder and manifest: a new run's, or the resumed run's (``--resume``)."""
    from ..sweep.store import RunStore

    manifest = None
    if args.resume is not None:
        out = Path(args.resume)
        if args.out is not None and Path(args.out).resolve() != out.resolve():
            raise MissionError(f"--out {args.out} and --resume {args.resume}: a resumed sweep writes to its own folder; give only --resume")
        manifest = RunStore(out).read_manifest()
        if scenario is None and args.scenario is not None:
            scenario = scenario_with_sets(args.scenario, args.set)
        if scenario is None:
            from ..scenario import scenario_from_dict

            scenario = scenario_from_dict(manifest["scenario"])
    else:
        out = out_dir(args.out, Path("reports") / scenario.folder / stamp())
    return scenario, out, manifest


def _print_sweep(out: Path, info: dict) -> None:
    """The comparison table and the one-line summary of a finished sweep."""
    import pandas as pd

    from ..sweep.report import display_comparison
    from ..sweep.stats import value_columns
    from ..sweep.store import RunStore

    comp = pd.read_csv(out / "comparison.csv")
    if len(comp):
        values = value_columns(RunStore(out).read_manifest())
        with pd.option_context("display.width", 200, "display.max_columns", 30, "display.max_colwidth", 40):
            print(display_comparison(comp, values).drop(columns=["segments"]).to_string(index=False))
    ran = f"{info['ran']} run now" + (f", {info['already_done']} already done" if info["already_done"] else "")
    print(f"{info['tasks']} tasks ({ran}) in {info['wall_s']:.1f} s; report: {out}/report.html")


def _sweep(args, argv: list[str], scenario=None) -> int:
    """A sweep: variants x controllers x seeds (x segments) as independent tasks (mission.sweep)."""
    from ..sweep import run_sweep
    from ..sweep.executor import scheduler_address

    scenario, out, manifest = _sweep_target(args, scenario)
    # Without a scenario file, --resume repeats the manifest's options; given ones must match it.
    recorded = manifest if (manifest is not None and args.scenario is None) else {}
    orbits = args.orbits if args.orbits is not None else recorded.get("orbits", scenario.mission.orbits)
    seeds = args.seeds if args.seeds is not None else recorded.get("seeds", scenario.sweep.seeds)
    chunk = args.chunk_orbits if args.chunk_orbits is not None else recorded.get("chunk_orbits", scenario.sweep.chunk_orbits)
    base_seed = args.seed if args.seed is not None else recorded.get("base_seed", scenario.seed)
    default_names = ",".join(recorded["controllers"]) if recorded else None
    names = _controllers(args.controllers or default_names, scenario)
    # Typed numbers meet the scenario's own limits (the recorded ones were checked when recorded).
    apply_flags(
        scenario,
        {
            "--orbits": ("mission.orbits", args.orbits),
            "--seeds": ("sweep.seeds", args.seeds),
            "--chunk-orbits": ("sweep.chunk_orbits", args.chunk_orbits),
            "--seed": ("seed", args.seed),
        },
    )
    check_workers(args.workers)
    _check_size(args, scenario, orbits, len(names), seeds, chunk)
    for flag, value in (("--cluster-timeout-s", args.cluster_timeout_s), ("--task-timeout-s", args.task_timeout_s)):
        if value is not None and not 0.1 <= value <= 1e6:
            raise MissionError(f"{flag}={value:g}: must be between 0.1 and 1e6 s")
    scheduler = scheduler_address(args.scheduler)
    if scheduler:
        from ..sweep.executor import check_address

        check_address(scheduler)  # a malformed address is one line before the folder is claimed
    claim = claim_out(out, "sweep", args.force, argv, args.prog, resume=args.resume is not None, auto=args.out is None and args.resume is None)
    out = claim.path
    if scheduler and args.workers is not None:
        print(f"note: --workers is ignored: the tasks run on the Dask cluster at {scheduler}", file=sys.stderr)
    try:
        info = run_sweep(
            scenario,
            names,
            seeds,
            orbits,
            chunk,
            base_seed,
            out,
            workers=args.workers,
            scheduler=scheduler,
            resume=args.resume is not None,
            quiet=args.quiet,
            argv=argv,
            cluster_timeout_s=args.cluster_timeout_s,
            task_timeout_s=args.task_timeout_s,
        )
        claim.finish()
    finally:
        claim.release()
    _print_sweep(out, info)
    return 0
