"""Run a sweep into a folder: plan, stream the tasks' results to disk, resume, tabulate, report.

``run_sweep`` is what ``python -m mission.run`` calls when sweep options are given. The files
of a run folder (besides ``parts/`` and ``manifest.json``, :mod:`.store`):

* ``tasks.csv`` — one row per task and controller (variant, controller, seed, segment), sorted so;
* ``summary.csv`` — one row per variant x controller x seed replicate, its segments pooled;
* ``comparison.csv`` — one row per variant x controller: each metric with its bootstrap interval;
* ``recalibrations.csv`` — every recalibration, sorted by task identity then time;
* ``metrics*.png``, ``roc.png``, ``report.html``;
* ``scenario.resolved.yaml``, ``provenance.json`` (the first command), ``resumes.json`` (later ones),
  ``run_stats.json`` (wall time, backend, peak memory: facts about the run, not results).

Every table is rebuilt from ``parts/`` alone, so a resumed run writes the same bytes as an
uninterrupted one.
"""

from __future__ import annotations

import contextlib
import json
import math
import resource
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from ..errors import MissionError
from ..files import RESUME_HINT, write_csv, write_text
from ..invocation import command
from ..reporting.provenance import command_line
from .executor import ClusterError, make_backend, run_tasks
from .stats import comparison, per_seed, sort_recalibrations, sort_tasks, value_columns
from .store import RunStore
from .tasks import Plan
from .tasks import plan as make_plan

__all__ = ["run_sweep", "finalize", "PLAN_NOTICE_TASKS"]

#: From this many tasks, or variants, the plan takes over ~0.3 s: a line says it is coming.
PLAN_NOTICE_TASKS = 2000
PLAN_NOTICE_VARIANTS = 20


def run_sweep(
    scenario,
    controllers: list[str],
    seeds: int,
    orbits: float,
    chunk_orbits: float | None,
    base_seed: int,
    out: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    quiet: bool = False,
    argv: list[str] | None = None,
    retries: int = 2,
    cluster_timeout_s: float | None = None,
    task_timeout_s: float | None = None,
) -> dict:
    """Run (or continue) a sweep in ``out``; returns what was done (paths, counts, timings).

    ``chunk_orbits`` None: every task is one continuous mission of ``orbits``; a number cuts
    each mission into independent segments of that many orbits (:mod:`.tasks`).

    Raises:
        MissionError: the folder holds another sweep, a task failed, or a worker was lost too often.
    """
    from ..reporting.provenance import write_provenance
    from ..scenario import dump_scenario

    t0 = time.perf_counter()
    out = Path(out)
    plan = _plan(scenario, controllers, seeds, orbits, chunk_orbits, base_seed, quiet)
    store = RunStore(out)
    recorded = ["mission.run"] + list(argv or [])  # the command line, as provenance records it
    ids = {t.id for t in plan.tasks}
    with contextlib.ExitStack() as stack:
        if resume:
            store.resume(plan.manifest)
            stack.callback(store.close)
            _append_resume(out, recorded)
        else:
            store.check_new()
        done = store.done() & ids if resume else set()
        todo = [t for t in plan.tasks if t.id not in done]
        stats = _new_stats(len(plan.tasks), len(done))
        # The folder is a sweep (its manifest written) before the workers are reached, so a cluster that
        # cannot be reached, or is lost later, leaves a folder that --resume continues (issue 24).
        if not resume:
            store.create(plan.manifest)
            stack.callback(store.close)
            write_provenance(
                out,
                dump_scenario(scenario),
                recorded,
                base_seed,
                controllers=controllers,
                orbits=orbits,
                seeds=seeds,
                chunk_orbits=chunk_orbits,
                tasks=len(plan.tasks),
            )
        timeouts = {k: v for k, v in (("timeout_s", cluster_timeout_s), ("task_timeout_s", task_timeout_s)) if v is not None}
        # How to go on, for an exit at once (a second Ctrl-C, or one while a module loads: mission.cli)
        hint = f"continue with: {command('run')} --resume {out}"
        RESUME_HINT.append(hint)
        stack.callback(RESUME_HINT.remove, hint)
        _execute(todo, plan, store, stats, out, quiet, retries, (lambda: make_backend(workers, scheduler, **timeouts)) if todo else None)
        t2 = time.perf_counter()
        stats["parent_peak_rss_before_tables_MB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        try:
            files = finalize(out, plan, store)
        except KeyboardInterrupt:  # every task is stored: --resume only writes the tables
            raise KeyboardInterrupt(
                f"interrupted: {len(ids)} of {len(ids)} tasks are stored, the tables were not written; continue with: {command('run')} --resume {out}"
            ) from None
        stats["finalize_s"] = time.perf_counter() - t2
    stats["wall_s"] = time.perf_counter() - t0
    stats["parent_peak_rss_MB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    write_text(out / "run_stats.json", json.dumps(stats, indent=1) + "\n")
    return {"out": out, "files": files, **stats}


def _plan(scenario, controllers: list[str], seeds: int, orbits: float, chunk_orbits: float | None, base_seed: int, quiet: bool) -> Plan:
    """The sweep's tasks; a line first when planning them takes a while."""
    variants = math.prod(len(a.values) for a in scenario.sweep.grid)
    planned = variants * seeds * len(controllers) * (math.ceil(orbits / chunk_orbits - 1e-9) if chunk_orbits else 1)
    if (planned >= PLAN_NOTICE_TASKS or variants >= PLAN_NOTICE_VARIANTS) and not quiet:
        # planning takes ~0.15 ms a task and ~20 ms a variant (each is validated as a whole scenario): say so first
        print(f"{scenario.name}: planning {planned} tasks of {variants} variants ...", file=sys.stderr, flush=True)
    return make_plan(scenario, controllers, seeds, orbits, chunk_orbits, base_seed)


def _new_stats(tasks: int, already_done: int) -> dict:
    """The run's counters and timings (``run_stats.json``), before anything ran."""
    return {
        "tasks": tasks,
        "already_done": already_done,
        "ran": 0,
        "resubmitted": 0,
        "tasks_phase_s": 0.0,
        "task_wall_s": 0.0,
        "task_cpu_s": 0.0,
        "worker_peak_rss_MB": 0.0,
        "backend": None,
        "workers": None,
    }


def _execute(todo, plan, store: RunStore, stats: dict, out: Path, quiet: bool, retries: int, open_backend) -> None:
    """Run ``todo`` on the backend ``open_backend()`` opens (None: nothing to run); a lost cluster is one line that
    says how to go on."""
    ids = {t.id for t in plan.tasks}
    try:
        with open_backend() if open_backend is not None else contextlib.nullcontext() as backend:
            if backend is not None:
                _run(backend, todo, plan, store, stats, out, quiet, retries)
    except ClusterError as exc:
        stored = len(store.done() & ids)
        raise MissionError(f"{exc}; {stored}/{len(ids)} tasks stored: continue with --resume {out} (any cluster, or --scheduler local)") from None


def _run(backend, todo, plan, store: RunStore, stats: dict, out: Path, quiet: bool, retries: int) -> None:
    """Run ``todo`` on ``backend`` with a progress bar, storing each result as it arrives."""
    from tqdm.auto import tqdm

    ids = {t.id for t in plan.tasks}
    done = len(plan.tasks) - len(todo)
    name = plan.manifest["scenario"]["name"]
    stats["backend"], stats["workers"] = backend.name, backend.workers
    print(
        f"{name}: {len(plan.tasks)} tasks ({done} done, {len(todo)} to run) on the {backend.name} "
        f"({backend.workers} worker{'s' if backend.workers != 1 else ''})",
        file=sys.stderr,
    )
    bar = tqdm(total=len(plan.tasks), initial=done, unit="task", desc="sweep", disable=quiet, file=sys.stderr, dynamic_ncols=True)

    def on_result(result: dict) -> None:
        store.write(result)
        s = result["stats"]
        stats["ran"] += 1
        stats["task_wall_s"] += s["wall_s"]
        stats["task_cpu_s"] += s["cpu_s"]
        stats["worker_peak_rss_MB"] = max(stats["worker_peak_rss_MB"], s["maxrss_kb"] / 1024)
        bar.set_postfix_str(result["task"], refresh=False)
        bar.update(1)

    # The store's first write loads the parquet engine (pyarrow, ~0.3 s): load it now, so that a Ctrl-C as the
    # first result arrives lands in the run, which says how to resume, not in an import.
    with contextlib.suppress(ImportError):
        from pandas.io.parquet import get_engine

        get_engine("auto")
    t1 = time.perf_counter()
    try:
        stats["resubmitted"] = run_tasks(todo, backend, on_result, retries=retries)
    except KeyboardInterrupt:
        bar.close()
        # The command's one line (mission.cli.guarded prints a KeyboardInterrupt's message when it has one).
        raise KeyboardInterrupt(
            f"interrupted: {len(store.done() & ids)} of {len(ids)} tasks are stored; continue with: {command('run')} --resume {out}"
        ) from None
    bar.close()
    stats["tasks_phase_s"] = time.perf_counter() - t1


def _append_resume(out: Path, command: list[str]) -> None:
    path = out / "resumes.json"
    past = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else []
    past.append({"command": command_line(command), "utc": datetime.now(timezone.utc).isoformat(timespec="seconds")})
    write_text(path, json.dumps(past, indent=1) + "\n")


def finalize(out: Path, plan, store: RunStore) -> list[Path]:
    """Rebuild every table and the report from the stored parts (only when every task is there)."""
    from .report import write_report

    manifest = plan.manifest
    ids = {t.id for t in plan.tasks}
    done = store.done() & ids
    if done != ids:
        raise MissionError(f"{out}: {len(ids - done)} tasks are missing; run again with --resume {out}")
    controllers = manifest["controllers"]
    values = value_columns(manifest)
    tasks = sort_tasks(store.load("summary", done), controllers)
    recal = sort_recalibrations(store.load("recalibrations", done), controllers)
    seeds = per_seed(tasks, recal, values)
    comp = comparison(tasks, values, manifest["base_seed"], controllers)
    files = [
        write_csv(out / "tasks.csv", tasks),
        write_csv(out / "summary.csv", seeds),
        write_csv(out / "comparison.csv", comp),
        write_csv(out / "recalibrations.csv", recal),
    ]
    horizons = {v.index: float(v.plain["benchmark"]["time_limit_s"]) for v in plan.variants}
    files += write_report(out, manifest, comp, seeds, recal, values, horizons)
    return files + [out / "report.html"]
