"""The plan of a sweep and the one function its workers run.

A **task** is ``(variant, seed_index, segment, controller)``: one controller flying one
mission (or one segment of it) of one scenario variant with one replicate's seed (one summary
row). A task is a pure function of its fields — :func:`run_task` returns the same records
wherever and whenever it runs — so tasks can run in any order, on any worker, any number of
times; the parallelism comes from seeds, variants and controllers.

* **Variants**: every combination of the ``sweep.grid`` values, each built by writing the
  values into the scenario's plain dict and re-parsing it (so every variant is validated
  like a scenario file).
* **Continuous by default**: without ``chunk_orbits`` a task is the whole mission of the
  requested length, one continuous run carrying its thermal, power and alignment state and
  the mount's disturbances from start to end: a year is a year.
* **Segments** (``chunk_orbits`` given): a mission of N orbits is split into
  ``ceil(N / chunk_orbits)`` *independent* segments; segment k starts at orbit
  ``k * chunk_orbits`` (``orbit.start_utc`` moved on by that many periods, so the orbit
  geometry, seasons and passes are those of a continuous run) from the scenario's initial
  state (thermal, battery, a freshly aligned fibre, a mount at rest). The report says which
  of the two a sweep was.
* **Seeds**: each (replicate, segment) gets its own seed from
  ``numpy.random.SeedSequence(base_seed, spawn_key=(seed_index, segment))`` — keyed by the
  task's identity, never by the order tasks finish. The variant and the controller are not in
  the key on purpose: the engine splits the seed into named streams (:mod:`mission.streams`:
  the creep, each event kind, the monitor's and the alignment counts), none keyed by the
  controller, and each draws the same numbers whatever the variant's values, so every
  controller and every variant of a (replicate, segment) faces the same disturbances (common
  random numbers): their differences are theirs, not noise.
"""

from __future__ import annotations

import copy
import gc
import json
import math
import os
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from datetime import timedelta
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ScenarioError
from ..schema import to_plain
from .config import SweepConfig, split_path

__all__ = ["Variant", "Task", "Plan", "build_variants", "plan", "derive_seed", "run_task", "init_worker", "CRASH_ENV"]

#: Test hook: ``TASK_ID@MARKER`` makes the worker running TASK_ID exit abruptly the first time
#: (when MARKER does not exist yet), as a killed machine would; the executor must retry it.
CRASH_ENV = "MISSION_SWEEP_TEST_CRASH"


@dataclass(frozen=True)
class Variant:
    """One point of the grid: its index, the swept values and the resolved scenario as a plain dict."""

    index: int
    values: tuple[tuple[str, Any], ...]
    plain: dict = field(compare=False, repr=False)


@dataclass(frozen=True)
class Task:
    """One unit of work (see the module docstring); ``scenario`` is the variant's plain dict."""

    variant: int
    seed_index: int
    segment: int
    start_orbit: float
    orbits: float
    seed: int
    controller: str
    controller_index: int  # its place in the sweep's controller list (the order of the tables)
    values: tuple[tuple[str, Any], ...]
    scenario: dict = field(compare=False, repr=False, hash=False)
    inputs: tuple[tuple[str, str], ...] = ()  # (file, sha256) the task reads: a worker checks it has the same

    @property
    def id(self) -> str:
        """The task's name, also its file name in the run folder."""
        return f"v{self.variant:04d}-s{self.seed_index:04d}-g{self.segment:05d}-{self.controller}"

    @property
    def sort_key(self) -> tuple:
        """The order of the manifest and of the tables: variant, controller (as given), seed, segment."""
        return (self.variant, self.controller_index, self.seed_index, self.segment)

    def describe(self) -> dict:
        """The task as the manifest lists it."""
        return {
            "id": self.id,
            "variant": self.variant,
            "controller": self.controller,
            "seed_index": self.seed_index,
            "segment": self.segment,
            "start_orbit": self.start_orbit,
            "orbits": self.orbits,
            "seed": self.seed,
        }


@dataclass(frozen=True)
class Plan:
    """What a sweep will run, and its manifest (what ``--resume`` compares)."""

    variants: list[Variant]
    tasks: list[Task]
    manifest: dict


def _set(data: dict, path: str, value: Any, where: str) -> None:
    tokens = split_path(path, where)
    node: Any = data
    for k, (name, index) in enumerate(tokens):
        last = k == len(tokens) - 1
        if index is None:
            if last:
                node[name] = value
            else:
                node = node[name]
            continue
        seq = node[name]
        if not isinstance(seq, list) or not 0 <= index < len(seq):
            n = len(seq) if isinstance(seq, list) else 0
            raise ScenarioError(where, path, f"index {index} is out of range: {name} has {n} entries in this scenario")
        if last:
            seq[index] = value
        else:
            node = seq[index]


def build_variants(scenario) -> list[Variant]:
    """Every variant of ``scenario.sweep.grid``, each re-parsed and validated as a whole scenario.

    Raises:
        ScenarioError: naming the sweep entry whose value the scenario rejects.
    """
    from ..scenario import scenario_from_dict

    base = to_plain(scenario)
    base["sweep"] = to_plain(SweepConfig())  # a variant is a plain scenario
    grid = scenario.sweep.grid
    out = []
    for index, combo in enumerate(scenario.sweep.variants()):
        data = copy.deepcopy(base)
        for i, (path, value) in enumerate(combo):
            _set(data, path, value, f"sweep.grid[{i}].path")
        try:
            parsed = scenario_from_dict(data)
        except ScenarioError as exc:
            for i, (path, value) in enumerate(combo):
                if exc.path == path:
                    j = grid[i].values.index(value)
                    raise ScenarioError(f"sweep.grid[{i}].values[{j}]", value, f"{path} {exc.expected}") from None
            shown = ", ".join(f"{p}={v!r}" for p, v in combo)
            raise ScenarioError(exc.path, exc.value, f"{exc.expected} (in the sweep variant {shown})") from None
        out.append(Variant(index, combo, to_plain(parsed)))
    return out


def _model_file(path: str) -> Path:
    """A policy path as the SAC controller resolves it (the working folder, then the shipped policies)."""
    from ..controllers.sac import resolve_policy_path

    return resolve_policy_path(path)


_hashes: dict = {}


def _sha256(path: Path) -> str:
    import hashlib

    st = path.stat()
    key = (str(path), st.st_mtime_ns, st.st_size)
    if key not in _hashes:
        _hashes[key] = hashlib.sha256(path.read_bytes()).hexdigest()
    return _hashes[key]


def input_files(plain: dict, controllers) -> tuple[tuple[str, str], ...]:
    """The files a variant's tasks read (the SAC policy and its description), with their SHA-256."""
    if "sac" not in controllers:
        return ()
    model = plain["controllers"]["sac"]["model_path"]
    out = []
    for name in (model, model + ".json"):
        p = _model_file(name)
        if p.is_file():
            out.append((name, _sha256(p)))
    return tuple(out)


def _check_inputs(task: Task) -> None:
    from ..errors import ModelFileError

    for name, digest in task.inputs:
        p = _model_file(name)
        if not p.is_file():
            raise ModelFileError(f"{name}: missing on this worker; give every worker the file the sweep was planned with (sha256 {digest[:12]}...)")
        if _sha256(p) != digest:
            raise ModelFileError(
                f"{name}: not the file the sweep was planned with (sha256 {digest[:12]}...) on this "
                "worker; give every worker the same file, or start a new sweep"
            )


def derive_seed(base_seed: int, seed_index: int, segment: int) -> int:
    """The seed of replicate ``seed_index``, segment ``segment`` (63 bits, from a SeedSequence)."""
    state = np.random.SeedSequence(base_seed, spawn_key=(seed_index, segment)).generate_state(1, dtype=np.uint64)
    return int(state[0] >> np.uint64(1))


def segments(orbits: float, chunk_orbits: float | None) -> list[tuple[float, float]]:
    """``(start_orbit, orbits)`` of each segment of a mission of ``orbits`` orbits (None: one, continuous)."""
    if chunk_orbits is None:
        return [(0.0, float(orbits))]
    n = max(1, math.ceil(orbits / chunk_orbits - 1e-9))
    out = []
    for k in range(n):
        start = k * chunk_orbits
        length = min(chunk_orbits, orbits - start)
        if length > 1e-9:
            out.append((start, length))
    return out


def plan(scenario, controllers: list[str], seeds: int, orbits: float, chunk_orbits: float | None, base_seed: int) -> Plan:
    """Variants x seeds x segments x controllers, one task each (``chunk_orbits`` None: one continuous segment).

    The queue runs segment by segment (then variant, seed, controller): neighbours in it share
    an orbit, which a worker keeps for the next task (an orbit depends on the segment and the
    orbit fields, not on the seed or the controller). The manifest lists the tasks in the
    order of the tables: variant, controller, seed, segment.
    """
    from .._version import __version__

    variants = build_variants(scenario)
    segs = segments(orbits, chunk_orbits)
    names = tuple(controllers)
    inputs = {v.index: input_files(v.plain, names) for v in variants}  # (the manifest lists them per variant)
    tasks = []
    for g, (start, length) in enumerate(segs):
        for v in variants:
            for s in range(seeds):
                for c, name in enumerate(names):
                    tasks.append(Task(v.index, s, g, start, length, derive_seed(base_seed, s, g), name, c, v.values, v.plain, input_files(v.plain, (name,))))
    manifest = {
        "format": "mission-sweep/2",  # 2: a task per controller; continuous unless chunk_orbits
        "mission": __version__,
        "numpy": np.__version__,
        "scenario": to_plain(scenario),
        "controllers": list(controllers),
        "seeds": seeds,
        "base_seed": base_seed,
        "orbits": orbits,
        "chunk_orbits": chunk_orbits,
        "continuous": chunk_orbits is None,
        "variants": [{"variant": v.index, "values": {p: val for p, val in v.values}} for v in variants],
        "input_files": {name: digest for v in variants for name, digest in inputs[v.index]},
        "tasks": [t.describe() for t in sorted(tasks, key=lambda t: t.sort_key)],  # in the order of the tables
    }
    return Plan(variants, tasks, json.loads(json.dumps(manifest)))


# --- the worker side ------------------------------------------------------------------------

# A worker keeps the last few segment scenarios and orbits (the queue's neighbours share them);
# few, because an orbit of a long segment is large (~10 MB per 1,000 orbits).
_scenarios: OrderedDict = OrderedDict()
_orbits: OrderedDict = OrderedDict()


def _cached(cache: OrderedDict, key, make, size: int = 2):
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    while len(cache) >= size:
        cache.popitem(last=False)
    value = make()
    cache[key] = value
    return value


def segment_scenario(plain: dict, start_orbit: float):
    """The variant's scenario for a segment starting ``start_orbit`` orbits into the mission."""
    from ..engine import orbit_period_s
    from ..orbit.ephemeris import start_time
    from ..scenario import scenario_from_dict

    scenario = scenario_from_dict(copy.deepcopy(plain))
    if start_orbit == 0:
        return scenario
    cfg = scenario.orbit
    t = start_time(cfg) + timedelta(seconds=start_orbit * orbit_period_s(cfg))
    data = copy.deepcopy(plain)
    data["orbit"]["start_utc"] = t.utc_datetime().isoformat().replace("+00:00", "Z")
    if not cfg.uses_tle and cfg.epoch_utc is None:  # mean elements: their epoch stays where it was
        data["orbit"]["epoch_utc"] = start_time(cfg).utc_datetime().isoformat().replace("+00:00", "Z")
    return scenario_from_dict(data)


def init_worker(env: dict[str, str]) -> None:
    """Pool initializer: forward the variables a worker must see (the test hook); die with the parent, leave
    Ctrl-C to the command (:func:`mission.parallel.init_worker`)."""
    from ..parallel import init_worker as common

    os.environ.update(env)
    common()
    # What the worker imported (scipy, the run's modules: ~1e6 objects) lives as long as it does:
    # keep it out of the collections, so the gc.collect() after each task scans only that task's objects.
    gc.freeze()


def _crash_hook(task_id: str) -> None:
    spec = os.environ.get(CRASH_ENV)
    if not spec:
        return
    import multiprocessing

    target, _, marker = spec.partition("@")
    if target != task_id or multiprocessing.parent_process() is None:  # never kill the command itself
        return
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return  # the retry: run normally
    os.close(fd)
    os._exit(17)


def run_task(task: Task) -> dict:
    """Run one task (see :func:`_run_task`); errors a user can cause come back as a plain MissionError."""
    from ..errors import MissionError

    try:
        return _run_task(task)
    except MissionError as exc:  # ScenarioError's constructor takes three arguments: it would not unpickle
        raise MissionError(str(exc)) from None


def _run_task(task: Task) -> dict:
    """Run one task; returns its rows (``summary``: one row, ``recalibrations``) and ``stats``.

    ``stats`` (wall time, the worker's peak memory) describe the run, not the result: they are
    kept out of the tables so that the tables are bit-identical wherever the task ran.
    """
    import resource

    from ..engine import orbit_for, run_mission

    t0, c0 = time.perf_counter(), time.process_time()
    _crash_hook(task.id)
    _check_inputs(task)
    key = json.dumps(task.scenario, sort_keys=True)
    scenario = _cached(_scenarios, (key, task.start_orbit), lambda: segment_scenario(task.scenario, task.start_orbit))
    okey = (scenario.orbit, scenario.stations, scenario.mission.step_s, task.orbits)
    orbit = _cached(_orbits, okey, lambda: orbit_for(scenario, task.orbits))
    offset_s = task.start_orbit * orbit.period_s
    name = task.controller
    # No timeline: a continuous task's would grow with the mission (a year at 60 s is ~10^6 rows).
    res = run_mission(scenario, name, seed=task.seed, orbits=task.orbits, orbit=orbit, timeline=False)
    ident = {
        "task": task.id,
        "variant": task.variant,
        **{p: v for p, v in task.values},
        "controller": name,
        "seed_index": task.seed_index,
        "segment": task.segment,
    }
    rest = {k: v for k, v in res.summary.items() if k not in ("scenario", "controller", "orbits", "seed")}
    summary = [
        {"scenario": res.scenario, **ident, "start_orbit": task.start_orbit, "orbits": task.orbits, "seed": task.seed, "duration_s": res.duration_s, **rest}
    ]
    recal = [
        {"task": task.id, "variant": task.variant, "seed_index": task.seed_index, "segment": task.segment, **r, "mission_start_s": offset_s + r["start_s"]}
        for r in res.recalibrations
    ]
    # A run leaves reference cycles (SimPy processes and the satellite refer to each other) holding its
    # arrays; the collector's oldest generation runs rarely, so collect now: flat memory over any task count.
    gc.collect()
    stats = {
        "wall_s": time.perf_counter() - t0,
        "cpu_s": time.process_time() - c0,
        "maxrss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
        "pid": os.getpid(),
    }
    return {"task": task.id, "summary": summary, "recalibrations": recal, "stats": stats}
