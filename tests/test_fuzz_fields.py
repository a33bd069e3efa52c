"""Every numeric field at both ends of its range: the physics runs or refuses in one line (issue 24).

The cases are generated from the schema (``describe(Scenario)``; a list's fields on its first
entry): each number at its lowest and highest accepted value (a strict bound is approached to 1 ppm; an open upper end is tried at
10⁶). Each scenario is validated; then the physics a command would run on it is run, briefly: the
source model (degeneracy, the benchmark temperature, Z0) and one benchmark trial for the source,
bench, controller and benchmark fields (of the controller a ``controllers.NAME`` field belongs to;
of the heuristic and the model-based controllers otherwise), a tenth of an orbit of the mission
for the others (two orbits, through the first ground pass, for the link's fields). What must never happen: an exception that is not a
one-line :class:`MissionError`, or a case that runs past its deadline (a hang).
"""

from __future__ import annotations

import math
import re
import signal
import time

import pytest

from mission.errors import MissionError
from mission.scenario import Scenario, load_scenario
from mission.schema import describe

#: Each case's deadline [s] (the slowest in-range case takes ~3 s on a loaded CI core).
CASE_DEADLINE_S = 20.0
#: The whole sweep's budget [s]: it took 37 s on a shared 2-core machine.
BUDGET_S = 90.0
_BOUND = re.compile(r"(>=|<=|>|<) (-?[0-9.]+(?:e[+-]?[0-9]+)?)")


def _extremes(doc: str, is_int: bool) -> list[float]:
    bounds = dict(_BOUND.findall(doc.rsplit("(", 1)[-1])) if doc.endswith(")") else {}
    lo = float(bounds[">="]) if ">=" in bounds else None
    hi = float(bounds["<="]) if "<=" in bounds else None
    if lo is None and ">" in bounds:
        v = float(bounds[">"])
        lo = v + max(abs(v) * 1e-6, 1e-6)
    if hi is None and "<" in bounds:
        v = float(bounds["<"])
        hi = v - max(abs(v) * 1e-6, 1e-6)
    hi = 1e6 if hi is None else hi
    lo = -1e6 if lo is None else lo
    if is_int:
        lo, hi = math.ceil(lo), math.floor(hi)
    return [lo, hi]


def _cases() -> list[tuple[str, float]]:
    out = []
    for d in describe(Scenario):
        if d.type not in ("float", "int", "float or null", "int or null"):
            continue
        path = d.path.replace("[]", "[0]")  # a list's entries: the first one (smoke.yaml has stations and events)
        out += [(path, v) for v in _extremes(d.doc, d.type.startswith("int"))]
    return out


CASES = _cases()
_BENCH_SECTIONS = ("source", "bench", "controllers", "benchmark")


def _controllers_for(path: str) -> list[str]:
    """The controller a ``controllers.NAME.*`` field belongs to; the heuristic and the model-based one otherwise."""
    from mission.controllers.config import CONTROLLER_NAMES

    parts = path.split(".")
    if parts[0] == "controllers" and parts[1] in CONTROLLER_NAMES:
        return [parts[1]]
    return ["ha", "model"]


class _Hang(Exception):
    pass


def _probe(scenario) -> None:
    """The source model's solutions every command needs (the degeneracy, the benchmark temperature, Z0)."""
    from mission.source.model import SourceModel

    model = SourceModel.from_config(scenario.source, scenario.bench)
    model.crystal.degeneracy_temperature_C()
    model.benchmark_temperature_C(scenario.benchmark)
    assert math.isfinite(model.coupling.optimum_z_um)


#: The extremes that once crashed or ran for minutes (issue 24, after issue 20's focused source and thermal geometry):
#: each now runs (the sweep below holds them) or is refused by a physical bound of the schema.
FORMERLY_BROKEN_RUN = [("source.crystal.length_mm", 100.0), ("source.crystal.expansion_alpha_per_K", 0.000999), ("thermal.environment.earth_view_factor", 0.0)]
FORMERLY_BROKEN_REFUSED = ["thermal.environment.deep_space_K", "thermal.initial.structure_C", "thermal.initial.bench_C", "thermal.initial.oven_C"]


def test_the_formerly_broken_extremes_are_swept_or_refused_by_a_physical_bound():
    for case in FORMERLY_BROKEN_RUN:
        assert case in CASES, case
    base = load_scenario("scenarios/smoke.yaml")
    for path in FORMERLY_BROKEN_REFUSED:  # 1e6 K or degC is no satellite: one line naming the field and its bound
        with pytest.raises(MissionError) as err:
            base.replace(**{path: 1e6})
        assert "\n" not in str(err.value) and path in str(err.value) and "<= " in str(err.value)


def test_the_cases_cover_every_numeric_field():
    assert len(CASES) >= 500  # 2 x 258 numbers: the generator did not silently lose the schema
    assert ("source.crystal.poling_period_um", 1.000001) in CASES


def test_every_numeric_field_at_its_extremes_runs_or_is_refused_in_one_line():
    from mission.engine.run import orbit_for, run_mission
    from mission.experiment.trials import run_benchmark

    base = load_scenario("scenarios/smoke.yaml")
    failures = []
    t0 = time.monotonic()
    old = signal.signal(signal.SIGALRM, lambda *a: (_ for _ in ()).throw(_Hang()))
    try:
        for path, value in CASES:
            signal.setitimer(signal.ITIMER_REAL, CASE_DEADLINE_S)
            try:
                try:
                    sc = base.replace(**{path: value, "benchmark.time_limit_s": 600})
                except MissionError as exc:
                    assert "\n" not in str(exc), (path, value, str(exc))
                    continue
                _probe(sc)
                if path.split(".")[0] in _BENCH_SECTIONS:
                    run_benchmark(sc, _controllers_for(path), 1, 1, progress=False)
                else:  # the link's physics runs in passes: smoke.yaml's first one ends at 1.97 orbits
                    n = min(sc.mission.orbits, 2.0 if path.startswith("link.") else 0.1)
                    run_mission(sc, "oracle", 1, n, orbit_for(sc, n))
            except MissionError as exc:
                if "\n" in str(exc):
                    failures.append(f"{path}={value}: a message of several lines: {exc!s:.200}")
            except _Hang:
                failures.append(f"{path}={value}: still running after {CASE_DEADLINE_S:g} s")
            except Exception as exc:  # noqa: BLE001 - what the test is looking for
                failures.append(f"{path}={value}: {type(exc).__name__}: {exc!s:.200}")
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
    finally:
        signal.signal(signal.SIGALRM, old)
    took = time.monotonic() - t0
    assert not failures, "\n".join(failures)
    assert took < BUDGET_S, f"the sweep took {took:.0f} s (budget {BUDGET_S:g} s): make the probe cheaper"
