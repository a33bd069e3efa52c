"""Wall time the user waits for ``mission run``: the quick start, the cost of each extra day, a year's report.

    python benchmarks/cli_wall.py [--repeats 3] [--year] [--skip-quick] [--skip-days] [--baseline DIR]

Three figures, each the fastest of ``--repeats`` fresh processes (``python -m mission run ...
--quiet --out TMP``, the same code as the ``mission`` command):

* **quick start**: ``mission run scenarios/leo.yaml`` as shipped (75 orbits x 3 controllers);
  issue 23's target is <= 4 s on 2 cores;
* **per extra day**: for the oracle and the HA alone, runs of 15 and 75 orbits; the slope
  ``(wall(75) - wall(15)) / (days(75) - days(15))`` is the wall time each extra simulated day costs
  through the CLI (start-up, engine, tables and report together); target <= 0.1 s/day;
* **a year's report** (``--year``, or ``--report-days 1,5,30,365``): one leo mission of each
  length with the oracle, in a fresh process, then ``write_mission_outputs(..., figures_too=True)``
  timed alone (the figures, pass table, CZML and page: what the CLI does after the last
  controller), wall and CPU time; target <= 3 s for 365 days, and the same for 1 day as for 365.
  The baseline's reports stop at ``--baseline-max-days`` (30: its year took minutes).

The last lines are issue 23's four figures against their targets (wall and CPU). The timed
processes share a disk cache (:mod:`mission.cache`) in a fresh folder: the first repeat fills it,
as a user's first run does, and the fastest of the repeats reads it, as every later run does;
``--cold`` turns it off (every process propagates the orbit and builds the source tables).
``mission run`` flies its controllers and draws its figures on every core (forked workers): on a
machine busy with other work the wall time includes waiting for a core.

The machine may be shared: compare the figures of one run with each other (ratios), not with
another run's. ``--baseline DIR`` (another checkout, e.g. ``/work/main``) measures the same
figures with DIR's code in the same run, interleaved, and prints the ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "leo.yaml"


#: What the last _wall call measured besides the wall time: the fastest CPU time (user + system) of the process.
LAST_CPU = {"s": float("nan")}


#: The disk cache (mission/cache.py) the timed processes use: a fresh folder per benchmark run, so the
#: first repeat fills it (a user's first run) and the others read it (every later run); --cold: none.
CACHE = {"dir": ""}


def _wall(args: list[str], repeats: int, root: Path = ROOT) -> float:
    """The fastest wall time of ``python -m mission ARGS --quiet --out TMP`` over ``repeats`` fresh processes.

    Also keeps the fastest CPU time (user + system, from ``getrusage(RUSAGE_CHILDREN)``) in
    :data:`LAST_CPU`: on a machine shared with other work the wall time includes waiting for a core,
    the CPU time does not (a single ``mission run`` is one process: on an idle machine they agree).
    """
    import resource

    env = {**os.environ, "PYTHONPATH": str(root), "MISSION_CACHE_DIR": CACHE["dir"]}
    best, best_cpu = float("inf"), float("inf")
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "mission", *args, "--quiet", "--out", str(Path(tmp) / "run")],
                check=True,
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                cwd=tmp,
            )
            best = min(best, time.perf_counter() - t0)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            best_cpu = min(best_cpu, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
    LAST_CPU["s"] = best_cpu
    return best


def _report_s(days: float, controller: str = "oracle") -> tuple[float, float, float, int]:
    """(engine s, report wall s, report CPU s, timeline rows) of one ``days``-long leo mission, the report timed alone."""
    from mission.engine import orbit_for, run_mission

    try:
        from mission.reporting.mission_page import write_mission_outputs
    except ImportError:  # a baseline from before write_mission_outputs moved to mission_page
        from mission.reporting.mission_report import write_mission_outputs  # type: ignore[attr-defined,no-redef]
    from mission.scenario import load_scenario

    scenario = load_scenario(SCENARIO)
    t0 = time.perf_counter()
    orbits = days * 86400.0 / orbit_for(scenario, 1.0).period_s
    orbit = orbit_for(scenario, orbits)
    result = run_mission(scenario, controller, scenario.seed, orbits, orbit)
    engine = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        write_mission_outputs(out, scenario, [result], orbit, figures_too=False)  # as the CLI does after each
        t1, c1 = time.perf_counter(), time.process_time()
        write_mission_outputs(out, scenario, [result], orbit, figures_too=True)
        report, cpu = time.perf_counter() - t1, time.process_time() - c1
    return engine, report, cpu, len(result.timeline)


def _report_in(root: Path, days: float) -> tuple[float, float, float, int]:
    """:func:`_report_s` in a fresh process running ``root``'s code."""
    env = {**os.environ, "PYTHONPATH": str(root), "MISSION_CACHE_DIR": CACHE["dir"]}
    proc = subprocess.run([sys.executable, __file__, "--report-child", str(days)], check=True, env=env, capture_output=True, text=True)
    engine, report, cpu, rows = json.loads(proc.stdout.strip().splitlines()[-1])
    return engine, report, cpu, rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, default=None, help="another checkout to measure in the same run")
    parser.add_argument("--report-child", type=float, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--repeats", type=int, default=3, help="fresh processes per figure (the fastest counts)")
    parser.add_argument("--year", action="store_true", help="also time a 365-day oracle mission's report (~1 min)")
    parser.add_argument("--skip-quick", action="store_true", help="skip the quick start")
    parser.add_argument("--year-head-only", action="store_true", help="time the year's report for HEAD only")
    parser.add_argument("--report-days", default=None, help="time the report of oracle missions of these lengths [days], e.g. 1,5,30,365 (--year: 1,365)")
    parser.add_argument(
        "--baseline-max-days", type=float, default=30.0, help="the baseline's reports only up to this length (an old report of a year takes minutes)"
    )
    parser.add_argument("--skip-days", action="store_true", help="skip the per-day slope")
    parser.add_argument(
        "--cold", action="store_true", help="no disk cache (mission/cache.py): every process computes the orbit and the source tables, as a user's first run"
    )
    args = parser.parse_args()
    cache_tmp = None
    if not args.cold:
        cache_tmp = tempfile.TemporaryDirectory(prefix="mission-cache-")
        CACHE["dir"] = cache_tmp.name
    if args.report_child is not None:  # the child of _report_in
        print(json.dumps(_report_s(args.report_child)))
        return 0
    roots = {"HEAD": ROOT, **({"baseline": args.baseline.resolve()} if args.baseline else {})}
    print(
        f"python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load average "
        f"{', '.join(f'{v:.1f}' for v in os.getloadavg())}; fastest of {args.repeats}; "
        + ("no disk cache (--cold)" if args.cold else "a fresh disk cache (the first repeat fills it)")
    )
    figures: dict[str, dict[str, float]] = {k: {} for k in roots}
    if not args.skip_quick:
        _quick_start(roots, figures, args.repeats)
    if not args.skip_days:
        _per_day(roots, figures, args.repeats)
    if args.year or args.report_days:
        _reports(roots, figures, args)
    _verdict(figures["HEAD"])
    print(f"load average at the end {', '.join(f'{v:.1f}' for v in os.getloadavg())}")
    return 0


def _verdict(f: dict[str, float]) -> None:
    """Issue 23's figures in one table: what was measured against each target."""
    rows = [
        ("quick start: mission run scenarios/leo.yaml", "quick", 4.0, "s wall"),
        ("per extra simulated day, oracle (15 vs 75 orbits)", "oracle", 0.1, "s wall"),
        ("per extra simulated day, ha (15 vs 75 orbits)", "ha", 0.1, "s wall"),
        ("report of a 365-day oracle run", "report365", 3.0, "s wall"),
    ]
    print("\nissue 23's figures (HEAD):")
    for text, key, target, unit in rows:
        if key in f:
            cpu = {"quick": "quick_cpu", "oracle": "oracle_cpu", "ha": "ha_cpu", "report365": "report_cpu365"}[key]
            print(
                f"  {text:<52s} {f[key]:7.3f} {unit} (CPU {f.get(cpu, float('nan')):.3f} s)  target <= {target:g}  {'met' if f[key] <= target else 'NOT met'}"
            )


def _show(roots: dict[str, Path], figures: dict[str, dict[str, float]], key: str, text: str) -> None:
    """One line per checkout of figure ``key``, and HEAD / baseline beneath."""
    ratio = ""
    if "baseline" in roots and key in figures["baseline"] and figures["baseline"][key] > 0:
        ratio = f"  [HEAD / baseline = {figures['HEAD'][key] / figures['baseline'][key]:.2f}]"
    for label in roots:
        print(f"{label:<8} {text.format(v=figures[label][key])}")
    if ratio:
        print(f"         {ratio.strip()}")


def _quick_start(roots: dict[str, Path], figures: dict[str, dict[str, float]], repeats: int) -> None:
    """The quick start's wall and CPU time in each checkout."""
    for label, root in roots.items():
        figures[label]["quick"] = _wall(["run", str(SCENARIO)], repeats, root)
        figures[label]["quick_cpu"] = LAST_CPU["s"]
    _show(roots, figures, "quick", "quick start  mission run scenarios/leo.yaml: wall {v:.2f} s (target <= 4 s)")
    _show(roots, figures, "quick_cpu", "quick start  mission run scenarios/leo.yaml: CPU  {v:.2f} s")


def _per_day(roots: dict[str, Path], figures: dict[str, dict[str, float]], repeats: int) -> None:
    """The cost of an extra simulated day: 75 orbits less 15, per controller and checkout."""
    period_days = 5668.75 / 86400.0  # leo.yaml's orbital period
    for name in ("oracle", "ha"):
        for label, root in roots.items():
            short = _wall(["run", str(SCENARIO), "--controllers", name, "--orbits", "15"], repeats, root)
            short_cpu = LAST_CPU["s"]
            long = _wall(["run", str(SCENARIO), "--controllers", name, "--orbits", "75"], repeats, root)
            figures[label][f"{name}15"], figures[label][f"{name}75"] = short, long
            figures[label][name] = (long - short) / (60 * period_days)
            figures[label][name + "_cpu"] = (LAST_CPU["s"] - short_cpu) / (60 * period_days)
        for label in roots:
            f = figures[label]
            print(
                f"{label:<8} per day  {name:<6} 15 orbits {f[name + '15']:.2f} s, 75 orbits {f[name + '75']:.2f} s: "
                f"wall {f[name]:.3f} s, CPU {f[name + '_cpu']:.3f} s per extra simulated day (target <= 0.1)"
            )
        if "baseline" in roots and figures["baseline"][name + "_cpu"] > 0:
            print(f"         [CPU per day, HEAD / baseline = {figures['HEAD'][name + '_cpu'] / figures['baseline'][name + '_cpu']:.2f}]")


def _reports(roots: dict[str, Path], figures: dict[str, dict[str, float]], args: argparse.Namespace) -> None:
    """The report's wall and CPU time for oracle missions of ``--report-days`` lengths."""
    for days in [float(d) for d in (args.report_days or "1,365").split(",")]:
        for label, root in roots.items():
            if label == "baseline" and (args.year_head_only or days > args.baseline_max_days):
                continue
            engine, report, cpu, rows = _report_in(root, days)
            figures[label][f"report{days:g}"] = report
            figures[label][f"report_cpu{days:g}"] = cpu
            print(
                f"{label:<8} report  oracle, {days:g} days ({rows} timeline rows): engine {engine:.1f} s, "
                f"report wall {report:.2f} s, CPU {cpu:.2f} s (target for 365 days <= 3 s)"
            )


if __name__ == "__main__":
    raise SystemExit(main())
