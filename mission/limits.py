"""How much work one command may ask for, checked before anything runs (issue 24).

A scenario can be valid field by field and still ask for more than a machine holds: a sweep
grid of 10 axes x 10 values is 10¹⁰ variants, ``--orbits 55000 --set mission.step_s=1`` is 3 x 10⁸
engine steps (~150 GB of orbit tables), a million trials of every controller is millions of rows.
Each product below is computed from the arguments alone (no list is built) and compared with
its limit; over it, one :class:`~mission.errors.MissionError` line names the product, the
limit and the flag that lifts it (``--no-limits``), before any folder is claimed.

| product | limit |
|---|---|
| sweep variants (the grid's value counts multiplied) | :data:`MAX_VARIANTS` |
| sweep tasks (variants x seeds x segments x controllers) | :data:`MAX_TASKS` |
| engine steps of one mission (orbits x period / ``mission.step_s``) | :data:`MAX_STEPS` |
| estimated memory of one mission (steps x :data:`BYTES_PER_STEP`) | :data:`MAX_MEMORY_GB` |
| benchmark rows (trials x controllers) | :data:`MAX_TRIAL_ROWS` |
"""

from __future__ import annotations

import math

from .errors import MissionError

__all__ = [
    "MAX_VARIANTS",
    "MAX_TASKS",
    "MAX_STEPS",
    "BYTES_PER_STEP",
    "MAX_MEMORY_GB",
    "MAX_TRIAL_ROWS",
    "check_sweep_size",
    "check_mission_size",
    "check_benchmark_size",
    "OVERRIDE",
]

MAX_VARIANTS = 10_000
MAX_TASKS = 200_000
#: 10 years at the default 30 s step.
MAX_STEPS = 10_600_000
#: Peak memory per engine step, measured: the orbit tables of 60 orbits at a 1 s step (3.4 x 10⁵
#: steps) took 147 MB (``orbit_for``; ~450 B a step), rounded up for the records.
BYTES_PER_STEP = 600
MAX_MEMORY_GB = 8.0
MAX_TRIAL_ROWS = 2_000_000
OVERRIDE = "--no-limits"


def _refuse(what: str, value: float, limit: float, fix: str) -> MissionError:
    return MissionError(f"{what} = {value:.3g}, over the limit of {limit:.3g}; {fix}, or add {OVERRIDE} to run it anyway")


def check_sweep_size(axis_lengths: list[int], seeds: int, segments: int, controllers: int) -> None:
    """Refuse a sweep whose variants or tasks exceed :data:`MAX_VARIANTS` / :data:`MAX_TASKS`."""
    variants = math.prod(axis_lengths) if axis_lengths else 1
    if variants > MAX_VARIANTS:
        raise _refuse(f"sweep variants ({' x '.join(map(str, axis_lengths))} values of sweep.grid)", variants, MAX_VARIANTS, "sweep fewer fields or values")
    tasks = variants * seeds * segments * controllers
    if tasks > MAX_TASKS:
        raise _refuse(
            f"sweep tasks ({variants} variants x {seeds} seeds x {segments} segments x {controllers} controllers)",
            tasks,
            MAX_TASKS,
            "use fewer seeds, variants or segments (--chunk-orbits)",
        )


def check_mission_size(orbits: float, period_s: float, step_s: float, where: str = "mission.orbits") -> None:
    """Refuse one mission whose engine steps or estimated memory exceed :data:`MAX_STEPS` / :data:`MAX_MEMORY_GB`."""
    steps = orbits * period_s / step_s
    if steps > MAX_STEPS:
        raise _refuse(
            f"engine steps of one mission ({where} {orbits:g} x {period_s:.0f} s / mission.step_s {step_s:g} s)",
            steps,
            MAX_STEPS,
            "fly fewer orbits, a longer mission.step_s, or cut it with --chunk-orbits",
        )
    gb = steps * BYTES_PER_STEP / 1e9
    if gb > MAX_MEMORY_GB:
        raise _refuse(
            f"estimated memory of one mission ({steps:.3g} steps x {BYTES_PER_STEP} B, in GB)", gb, MAX_MEMORY_GB, "fly fewer orbits or a longer mission.step_s"
        )


def check_benchmark_size(trials: int, controllers: int) -> None:
    """Refuse a benchmark of more than :data:`MAX_TRIAL_ROWS` rows (trials x controllers)."""
    rows = trials * controllers
    if rows > MAX_TRIAL_ROWS:
        raise _refuse(f"benchmark rows ({trials} trials x {controllers} controllers)", rows, MAX_TRIAL_ROWS, "run fewer trials or controllers")
