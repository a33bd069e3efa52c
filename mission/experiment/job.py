"""One benchmark job: run the trials, tabulate, write the report (what ``python -m mission.benchmark`` calls)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from .tables import auc_table
from .trials import run_benchmark

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["BenchmarkRun", "benchmark_job"]


@dataclass(frozen=True)
class BenchmarkRun:
    """What a benchmark job produced: the per-trial table, the per-controller table, where, how long."""

    trials: pd.DataFrame
    auc: pd.DataFrame
    out: Path
    wall_s: float


def benchmark_job(
    scenario: Scenario, controllers: Sequence[str], trials: int, seed: int, out: Path, workers: int = 1, progress: bool = True, argv: Sequence[str] = ()
) -> BenchmarkRun:
    """Run every controller on the same start points and write ``trials.csv``, ``auc.csv``, ``roc.png``."""
    from ..reporting.benchmark_report import write_benchmark

    t0 = time.perf_counter()
    table = run_benchmark(scenario, list(controllers), trials, seed, workers=workers, progress=progress)
    wall = time.perf_counter() - t0
    auc = auc_table(table, scenario.benchmark.time_limit_s)
    write_benchmark(out, scenario, table, auc, ["mission.benchmark", *argv], seed, wall_s=round(wall, 2), controllers=list(controllers))
    return BenchmarkRun(table, auc, out, wall)
