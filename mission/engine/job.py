"""One mission job: every controller flies the same orbit, written as each finishes (``python -m mission.run``)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..parallel import fork_cores, fork_map
from .run import MissionResult, orbit_for, run_mission

if TYPE_CHECKING:
    from ..scenario import Scenario
    from .orbitdata import OrbitData

__all__ = ["MissionRun", "mission_job"]


@dataclass
class MissionRun:
    """What a mission job produced: one result per controller, the shared orbit, wall times."""

    results: list[MissionResult]
    orbit: OrbitData
    out: Path
    wall_s: dict[str, float] = field(default_factory=dict)
    total_s: float = 0.0
    #: the report's orbit-only outputs made while the controllers flew (:func:`~mission.reporting.mission_page.orbit_outputs`)
    made: dict[str, object] = field(default_factory=dict)


def mission_job(
    scenario: Scenario,
    controllers: Sequence[str],
    seed: int,
    orbits: float,
    out: Path,
    argv: Sequence[str] = (),
    progress: Callable[[float], object] | None = None,
    on_start: Callable[[str], object] | None = None,
    workers: int | None = None,
) -> MissionRun:
    """Fly ``orbits`` orbits with each controller, writing the tables after each and the report at the end.

    Args:
        scenario: the validated scenario.
        controllers: registry names (checked by the caller).
        seed: the run's seed.
        orbits: orbits to simulate.
        out: the run folder.
        argv: the command line, for provenance.
        progress: called with the orbits done since the last call.
        on_start: called with each controller's name as it starts (the names flying, when several fly at once).
        workers: processes flying the controllers at once (default: one per core, at most one per
            controller and one for the report's orbit-only outputs; 1: one after the other in this process). Every number is the same whatever
            the workers: each controller's run depends only on the scenario, the seed and the orbit.
    """
    from ..reporting.mission_page import write_mission_outputs
    from ..reporting.provenance import write_provenance
    from ..scenario import dump_scenario

    t0 = time.perf_counter()
    orbit = orbit_for(scenario, orbits)
    write_provenance(out, dump_scenario(scenario), ["mission.run", *argv], seed, controllers=list(controllers), orbits=orbits)
    run = MissionRun([], orbit, out)
    # One worker more than the controllers: the report's ground track and CZML are made beside them.
    workers = min(len(controllers) + 1, fork_cores()) if workers is None else max(1, min(workers, len(controllers) + 1))
    if workers > 1:
        _fly_forked(run, scenario, list(controllers), seed, orbits, workers, progress, on_start)
    for name in controllers if workers <= 1 else ():
        if on_start is not None:
            on_start(name)
        t1 = time.perf_counter()
        run.results.append(run_mission(scenario, name, seed, orbits, orbit, progress=progress))
        run.wall_s[name] = time.perf_counter() - t1
        write_mission_outputs(out, scenario, run.results, orbit, figures_too=False)  # keep what is finished
    if on_start is not None:
        on_start("writing the report")
    write_mission_outputs(out, scenario, run.results, orbit, figures_too=True, made=run.made)
    run.total_s = time.perf_counter() - t0
    return run


def _fly_forked(
    run: MissionRun,
    scenario: Scenario,
    controllers: list[str],
    seed: int,
    orbits: float,
    workers: int,
    progress: Callable[[float], object] | None,
    on_start: Callable[[str], object] | None,
) -> None:
    """Fly the controllers in ``workers`` processes forked from this one (:func:`~mission.parallel.fork_map`).

    A short run first builds here what every run builds the same way (the crystal's tables, the
    coupling's aberration table and optimum, the modules), so that each worker inherits it instead
    of building it again. The report's orbit-only outputs (the ground track, the CZML) are made by
    the first worker free, and this process imports the report's libraries while it waits. The
    tables are written after each controller, in the scenario's order.
    """
    from ..reporting.mission_page import orbit_outputs, write_mission_outputs

    if len(controllers) > 1:  # warms this process's caches (one controller: its worker builds them, once)
        run_mission(scenario, controllers[0], seed, min(orbits, 0.01), run.orbit)
    extra = orbit_outputs(run.out, scenario, run.orbit, orbits * run.orbit.period_s)
    tasks: list[str] = [*controllers, *extra]
    flying: list[str] = []

    def fly(task: str, send: Callable[[object], None]) -> tuple[object, float]:
        if task in extra:
            return extra[task](), 0.0
        send(("start", task))
        t1 = time.perf_counter()
        result = run_mission(scenario, task, seed, orbits, run.orbit, progress=lambda step: send(("progress", step)))
        return result, time.perf_counter() - t1

    def message(i: int, msg: Any) -> None:
        kind, value = msg
        if kind == "progress" and progress is not None:
            progress(value)
        elif kind == "start" and on_start is not None:
            flying.append(value)
            on_start(", ".join(flying))

    def meanwhile() -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot  # noqa: F401 - the report's figures need it; the workers are busy

    done: dict[int, MissionResult] = {}
    for i, (value, wall) in fork_map(fly, tasks, workers, message, meanwhile):
        if tasks[i] in extra:
            run.made[tasks[i]] = value
            continue
        done[i] = value  # type: ignore[assignment]
        run.wall_s[tasks[i]] = wall
        if tasks[i] in flying:
            flying.remove(tasks[i])
        run.results = [done[k] for k in sorted(done)]
        write_mission_outputs(run.out, scenario, run.results, run.orbit, figures_too=False)  # keep what is finished
    run.wall_s = {name: run.wall_s[name] for name in controllers}
