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
import time
from datetime import datetime, timezone
from pathlib import Path

from .cli import guarded, write_provenance
from .errors import MissionError
from .scenario import dump_scenario, load_scenario

__all__ = ["main"]


def _controllers(arg: str | None, scenario) -> list[str]:
    from .controllers import CONTROLLERS, make_controller

    names = [c.strip() for c in arg.split(",") if c.strip()] if arg else list(scenario.mission.controllers)
    for name in names:
        if name not in CONTROLLERS:
            raise MissionError(f"--controllers: unknown controller {name!r}; choose from {', '.join(CONTROLLERS)}")
        make_controller(name, scenario)  # fail fast on a missing model before any work
    return names


def _write_outputs(out: Path, scenario, results, orbit, figures_too: bool) -> list[Path]:
    import pandas as pd

    from .reporting.files import write_csv
    from .reporting.mission_report import SUMMARY_COLUMNS, plot_mission_roc, plot_timeline, write_html, write_timeline

    summary = pd.DataFrame([r.summary for r in results])
    summary = summary[SUMMARY_COLUMNS + [c for c in summary.columns if c not in SUMMARY_COLUMNS]]
    recal = pd.DataFrame([row for r in results for row in r.recalibrations])
    if recal.empty:
        recal = pd.DataFrame(columns=["controller", "orbit", "start_s", "end_s", "trigger", "aligned", "time_to_align_s", "energy_Wh"])
    timeline = pd.DataFrame([{"controller": r.controller, **row} for r in results for row in r.timeline])
    write_csv(out / "summary.csv", summary)
    write_csv(out / "recalibrations.csv", recal)
    write_timeline(out / "timeline.parquet", timeline)
    vib = pd.DataFrame([{"controller": r.controller, **v} for r in results for v in r.vibrations])
    write_csv(out / "vibrations.csv", vib)
    if not figures_too:
        return []
    figs = []
    period = orbit.period_s
    for r in results:
        figs.append(plot_timeline(timeline, recal, orbit, r.controller, out / f"timeline_{r.controller}.png",
                                  title=f"{scenario.name} — {r.controller}: {r.orbits:g} orbits"))
        # The orbit with the most recalibration activity, or the first.
        rc = recal[recal.controller == r.controller]
        k = int(rc.orbit.mode().iloc[0]) if len(rc) else 0
        figs.append(plot_timeline(timeline, recal, orbit, r.controller, out / f"timeline_orbit_{r.controller}.png",
                                  span_s=(k * period, (k + 1) * period), title=f"{scenario.name} — {r.controller}: orbit {k}"))
    if len(recal):
        figs.append(plot_mission_roc(recal, out / "roc.png", scenario.benchmark.time_limit_s,
                                     title=f"Modified ROC of {scenario.name}'s recalibrations"))
    write_html(out / "report.html", f"mission report — {scenario.name}", scenario.description.strip(),
               [("Summary", summary), ("Recalibrations", recal.head(200))], figs,
               notes=["uptime: share of mission time with the delivered pair rate >= 90 % of nominal (oven at its set "
                      "point, perfect alignment); pass_uptime: the same over ground passes only; roc_auc: the paper's "
                      "modified AUC over each recalibration's alignment time (controller working time, 60 min horizon)."])
    return figs


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m mission.run", description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", help="scenario YAML, e.g. scenarios/leo.yaml (optional with --resume)")
    parser.add_argument("--controllers", default=None, help="comma-separated (default: the scenario's mission.controllers)")
    parser.add_argument("--orbits", type=float, default=None, help="orbits to simulate (default: mission.orbits)")
    parser.add_argument("--seed", type=int, default=None, help="seed (default: the scenario's); a sweep's base seed")
    parser.add_argument("--out", default=None, help="output folder (default reports/<scenario>/<UTC stamp>/)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep = parser.add_argument_group("sweeps (any of these makes the run a sweep; see mission.sweep)")
    sweep.add_argument("--seeds", type=int, default=None, help="independent seeds (replicates) per variant and controller "
                                                               "(default: sweep.seeds)")
    sweep.add_argument("--chunk-orbits", type=float, default=None, help="orbits per task: longer runs are split into "
                                                                        "independent segments (default: sweep.chunk_orbits)")
    sweep.add_argument("--workers", type=int, default=None, help="local worker processes (default: the CPU count; 0: in "
                                                                 "this process)")
    sweep.add_argument("--scheduler", default=None, help="Dask scheduler address, e.g. tcp://10.0.0.5:8786 (default: "
                                                         "$DASK_SCHEDULER_ADDRESS; 'local' forces the local pool)")
    sweep.add_argument("--resume", default=None, metavar="DIR", help="continue the sweep in DIR: run only its missing tasks")
    return parser


@guarded
def main(argv: list[str] | None = None) -> int:
    """Run the mission for each controller and write the report (or run a sweep)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser().parse_args(argv)
    if args.scenario is None and args.resume is None:
        raise MissionError("give a scenario file, e.g. python -m mission.run scenarios/leo.yaml (or --resume DIR)")
    if args.resume is not None:
        return _sweep(args, argv)
    scenario = load_scenario(args.scenario)
    sweep_options = (args.seeds, args.chunk_orbits, args.workers, args.scheduler)
    if any(v is not None for v in sweep_options) or scenario.sweep.active:
        return _sweep(args, argv, scenario)
    return _single(args, argv, scenario)


def _single(args, argv: list[str], scenario) -> int:
    """One run per controller of the same mission (the command without sweep options)."""
    orbits = args.orbits if args.orbits is not None else scenario.mission.orbits
    if not orbits > 0:
        raise MissionError(f"--orbits={orbits:g}: must be > 0")
    seed = args.seed if args.seed is not None else scenario.seed
    names = _controllers(args.controllers, scenario)
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    out = Path(args.out) if args.out else Path("reports") / scenario.name / stamp

    from tqdm.auto import tqdm

    from .engine import orbit_for, run_mission

    t0 = time.perf_counter()
    print(f"{scenario.name}: propagating {orbits:g} orbits ...", file=sys.stderr)
    orbit = orbit_for(scenario, orbits)
    write_provenance(out, dump_scenario(scenario), ["mission.run"] + argv, seed, controllers=names, orbits=orbits)
    results, walls = [], {}
    bar = tqdm(total=len(names) * orbits, unit="orbit", desc="mission", disable=args.quiet, file=sys.stderr)
    for name in names:
        bar.set_postfix_str(name)
        t1 = time.perf_counter()
        results.append(run_mission(scenario, name, seed, orbits, orbit, progress=bar.update))
        walls[name] = time.perf_counter() - t1
        _write_outputs(out, scenario, results, orbit, figures_too=False)  # keep what is finished
    bar.close()
    _write_outputs(out, scenario, results, orbit, figures_too=True)
    import pandas as pd

    summary = pd.read_csv(out / "summary.csv")
    cols = ["controller", "recalibrations", "aligned_fraction", "roc_auc", "median_align_s", "uptime", "pass_uptime",
            "alignment_energy_Wh", "heater_energy_Wh", "min_state_of_charge"]
    with pd.option_context("display.width", 160, "display.max_columns", 20):
        print(summary[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    speed = ", ".join(f"{n}: {orbits * orbit.period_s / 86400 / w:.1f} sim-days/s" for n, w in walls.items())
    print(f"{orbits:g} orbits x {len(names)} controllers in {time.perf_counter() - t0:.1f} s ({speed}); report: {out}/report.html")
    return 0


def _sweep(args, argv: list[str], scenario=None) -> int:
    """A sweep: variants x controllers x seeds x segments as independent tasks (mission.sweep)."""
    from .sweep import run_sweep
    from .sweep.executor import scheduler_address
    from .sweep.report import display_comparison
    from .sweep.stats import value_columns
    from .sweep.store import RunStore

    manifest = None
    if args.resume is not None:
        out = Path(args.resume)
        if args.out is not None and Path(args.out).resolve() != out.resolve():
            raise MissionError(f"--out {args.out} and --resume {args.resume}: a resumed sweep writes to its own folder; "
                               "give only --resume")
        manifest = RunStore(out).read_manifest()
        if scenario is None and args.scenario is not None:
            scenario = load_scenario(args.scenario)
        if scenario is None:
            from .scenario import scenario_from_dict

            scenario = scenario_from_dict(manifest["scenario"])
    elif args.out:
        out = Path(args.out)
    else:
        out = Path("reports") / scenario.name / datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    # Without a scenario file, --resume repeats the manifest's options; given ones must match it.
    recorded = manifest if (manifest is not None and args.scenario is None) else {}
    orbits = args.orbits if args.orbits is not None else recorded.get("orbits", scenario.mission.orbits)
    seeds = args.seeds if args.seeds is not None else recorded.get("seeds", scenario.sweep.seeds)
    chunk = args.chunk_orbits if args.chunk_orbits is not None else recorded.get("chunk_orbits", scenario.sweep.chunk_orbits)
    base_seed = args.seed if args.seed is not None else recorded.get("base_seed", scenario.seed)
    default_names = ",".join(recorded["controllers"]) if recorded else None
    names = _controllers(args.controllers or default_names, scenario)
    if not orbits > 0:
        raise MissionError(f"--orbits={orbits:g}: must be > 0")
    if seeds < 1:
        raise MissionError(f"--seeds={seeds}: must be >= 1")
    if not chunk > 0:
        raise MissionError(f"--chunk-orbits={chunk:g}: must be > 0")
    if args.workers is not None and args.workers < 0:
        raise MissionError(f"--workers={args.workers}: must be >= 0 (0 runs the tasks in this process)")
    scheduler = scheduler_address(args.scheduler)
    if scheduler and args.workers is not None:
        print(f"note: --workers is ignored: the tasks run on the Dask cluster at {scheduler}", file=sys.stderr)
    info = run_sweep(scenario, names, seeds, orbits, chunk, base_seed, out, workers=args.workers, scheduler=scheduler,
                     resume=args.resume is not None, quiet=args.quiet, argv=argv)
    import pandas as pd

    comp = pd.read_csv(out / "comparison.csv")
    if len(comp):
        values = value_columns(RunStore(out).read_manifest())
        with pd.option_context("display.width", 200, "display.max_columns", 30, "display.max_colwidth", 40):
            print(display_comparison(comp, values).drop(columns=["segments"]).to_string(index=False))
    ran = f"{info['ran']} run now" + (f", {info['already_done']} already done" if info["already_done"] else "")
    print(f"{info['tasks']} tasks ({ran}) in {info['wall_s']:.1f} s; report: {out}/report.html")
    return 0


if __name__ == "__main__":
    sys.exit(main())
