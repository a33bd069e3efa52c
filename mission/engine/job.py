"""One mission job: every controller flies the same orbit, written as each finishes (``python -m mission.run``)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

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


def mission_job(scenario: Scenario, controllers: Sequence[str], seed: int, orbits: float, out: Path,
                argv: Sequence[str] = (), progress: Callable[[float], object] | None = None,
                on_start: Callable[[str], object] | None = None) -> MissionRun:
    """Fly ``orbits`` orbits with each controller, writing the tables after each and the report at the end.

    Args:
        scenario: the validated scenario.
        controllers: registry names (checked by the caller).
        seed: the run's seed.
        orbits: orbits to simulate.
        out: the run folder.
        argv: the command line, for provenance.
        progress: called with the orbits done since the last call.
        on_start: called with each controller's name as it starts.
    """
    from ..reporting.mission_page import write_mission_outputs
    from ..reporting.provenance import write_provenance
    from ..scenario import dump_scenario

    t0 = time.perf_counter()
    orbit = orbit_for(scenario, orbits)
    write_provenance(out, dump_scenario(scenario), ["mission.run", *argv], seed, controllers=list(controllers),
                     orbits=orbits)
    run = MissionRun([], orbit, out)
    for name in controllers:
        if on_start is not None:
            on_start(name)
        t1 = time.perf_counter()
        run.results.append(run_mission(scenario, name, seed, orbits, orbit, progress=progress))
        run.wall_s[name] = time.perf_counter() - t1
        write_mission_outputs(out, scenario, run.results, orbit, figures_too=False)  # keep what is finished
    if on_start is not None:
        on_start("writing the report")
    write_mission_outputs(out, scenario, run.results, orbit, figures_too=True)
    run.total_s = time.perf_counter() - t0
    return run
