"""Drawing and running the benchmark's trials: every controller from the same random start points.

Each trial's start point and each (trial, controller)'s noise stream come from
``numpy.random.SeedSequence(seed)`` keyed by the trial number and the controller's name,
so results do not depend on the order or the number of workers.
"""

from __future__ import annotations

import dataclasses
import zlib
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from ..controllers.base import Controller
from ..controllers.drive import run_trial, task_for
from ..controllers.onboard import LocalPeakRule
from ..controllers.registry import check_names, make_controller
from ..parallel import map_unordered
from ..source.model import SourceModel
from .config import BenchmarkConfig, StartDistribution

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["TRIAL_COLUMNS", "fixed_source", "draw_start", "draw_trials", "trial_rng", "run_trials_with", "run_benchmark"]

TRIAL_COLUMNS = [
    "controller",
    "trial",
    "start_r_um",
    "start_theta_rad",
    "start_z_um",
    "optimum_dx_um",
    "optimum_dy_um",
    "optimum_dz_um",
    "aligned",
    "time_to_align_s",
    "final_efficiency",
    "measurements",
    "moves",
    "measure_s",
    "move_s",
    "elapsed_s",
    "handed_over",
    "local_peak",
]


def fixed_source(scenario: Scenario) -> Scenario:
    """The scenario with the paper's fixed source: the optimum at (0, 0, Z0) in every trial, only the fibre's start varies."""
    start = dataclasses.replace(scenario.benchmark.start, optimum_lateral_max_um=0.0, optimum_axial_max_um=0.0)
    return dataclasses.replace(scenario, benchmark=dataclasses.replace(scenario.benchmark, start=start))


def _disc(rng: np.random.Generator, radius: float) -> tuple[float, float]:
    return radius * float(np.sqrt(rng.random())), float(rng.uniform(-np.pi, np.pi))  # uniform over the area


def draw_start(start: StartDistribution, z0_um: float, rng: np.random.Generator) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """One start point: the fibre's ``(r, theta, z)`` and the optimum's ``(dx, dy, dz)`` [um, rad]."""
    r, th = _disc(rng, start.start_lateral_max_um)
    z = z0_um + float(rng.uniform(-start.start_axial_max_um, start.start_axial_max_um))
    orr, oth = _disc(rng, start.optimum_lateral_max_um)
    dz = float(rng.uniform(-start.optimum_axial_max_um, start.optimum_axial_max_um))
    return (r, th, z), (orr * float(np.cos(oth)), orr * float(np.sin(oth)), dz)


def draw_trials(cfg: BenchmarkConfig, z0_um: float, n: int, seed: int, first: int = 0) -> pd.DataFrame:
    """The start points of trials ``first .. first + n - 1``; trial ``i`` depends only on (seed, i)."""
    rows = []
    for i in range(first, first + n):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0, i)))
        (r, th, z), (dx, dy, dz) = draw_start(cfg.start, z0_um, rng)
        rows.append({"trial": i, "start_r_um": r, "start_theta_rad": th, "start_z_um": z, "optimum_dx_um": dx, "optimum_dy_um": dy, "optimum_dz_um": dz})
    return pd.DataFrame(rows)


def trial_rng(seed: int, trial: int, controller: str) -> np.random.Generator:
    """The noise stream of one (trial, controller), independent of run order."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1, int(trial), zlib.crc32(controller.encode()))))


def run_trials_with(scenario: Scenario, controller: Controller, trials: pd.DataFrame | list[dict], seed: int) -> pd.DataFrame:
    """Run one controller object on the given start points (rows of :func:`draw_trials`)."""
    rows = trials.to_dict("records") if isinstance(trials, pd.DataFrame) else trials
    return pd.DataFrame(_run_rows(scenario, controller, rows, seed), columns=TRIAL_COLUMNS)


def _run_rows(scenario: Scenario, controller: Controller, rows: Sequence[dict[str, Any]], seed: int) -> list[dict]:
    model = SourceModel.from_config(scenario.source, scenario.bench)
    cfg = scenario.benchmark
    temp = model.benchmark_temperature_C(cfg)
    name = controller.name
    ob = scenario.onboard
    rule = LocalPeakRule.for_source(ob, model.coupling) if cfg.world else None
    out = []
    for row in rows:
        bench = model.bench(temp, world=cfg.world)
        bench.optimum_offset_um = (row["optimum_dx_um"], row["optimum_dy_um"], row["optimum_dz_um"])
        start = (row["start_r_um"], row["start_theta_rad"], row["start_z_um"])
        bench.position = bench.stage.clip(*start)
        if cfg.world:  # the satellite's knowledge: the biased estimate, a shutter count (the same for every controller)
            shutter = trial_rng(seed, row["trial"], "shutter")
            noise = shutter.poisson(float(bench.detector.rate(0.0)) * ob.noise_gate_s) / ob.noise_gate_s
            task = task_for(bench, cfg, (1.0 + ob.peak_rate_bias) * bench.max_rate_hz, noise, controller=controller, local_peak=rule)
        else:
            task = task_for(bench, cfg)
        res = run_trial(controller, bench, task, trial_rng(seed, row["trial"], name))
        handed = res.extra.get("fallback")
        out.append(
            {
                "controller": name,
                **row,
                "aligned": res.aligned,
                "time_to_align_s": res.time_to_align_s if res.aligned else np.nan,
                "final_efficiency": res.final_efficiency,
                "measurements": res.measurements,
                "moves": res.moves,
                "measure_s": res.measure_s,
                "move_s": res.move_s,
                "elapsed_s": res.elapsed_s,
                # Whether a policy handed the attempt on (sac_mission and its variants; empty for the others).
                "handed_over": bool(handed) if handed is not None else None,
                "local_peak": bool(res.local_peak),
            }
        )
    return out


def _run_chunk(args: tuple[Scenario, str, list[dict], int]) -> list[dict]:
    scenario, name, rows, seed = args
    return _run_rows(scenario, make_controller(name, scenario), rows, seed)


def run_benchmark(
    scenario: Scenario, controllers: Sequence[str], trials: int, seed: int, workers: int = 1, progress: bool | Callable[[int], object] = True
) -> pd.DataFrame:
    """Run every controller on the same ``trials`` start points; one row per trial and controller.

    Args:
        scenario: the validated scenario (its ``benchmark`` section).
        controllers: registry names.
        trials: number of start points.
        seed: the seed of the start points and of every (trial, controller) noise stream.
        workers: processes (1: this process); results do not depend on it.
        progress: show a progress bar (True), none (False), or call this with chunks done.
    """
    names = check_names(controllers)
    model = SourceModel.from_config(scenario.source, scenario.bench)
    z0 = model.bench(model.benchmark_temperature_C(scenario.benchmark), world=scenario.benchmark.world).z0_um
    starts = draw_trials(scenario.benchmark, z0, trials, seed).to_dict("records")
    size = max(1, min(50, trials // max(1, 4 * workers)))
    jobs = [(scenario, name, starts[i : i + size], seed) for name in names for i in range(0, trials, size)]
    chunks: list[list[dict] | None] = [None] * len(jobs)
    for index, rows in map_unordered(_run_chunk, jobs, workers=workers, progress=progress, desc="benchmark", unit="chunk"):
        chunks[index] = rows
    return pd.DataFrame([row for chunk in chunks for row in (chunk or [])], columns=TRIAL_COLUMNS)
