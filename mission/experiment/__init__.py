"""The paper's alignment experiment (the benchmark): every controller from the same random start points.

* :mod:`.config` — the ``benchmark:`` scenario section (start distribution, success rule);
* :mod:`.trials` — drawing start points and running controllers on them;
* :mod:`.tables` — the per-controller table (:func:`mission.metrics.alignment_stats` each);
* :mod:`.job` — one benchmark job, run and written (the files and plots:
  :mod:`mission.reporting.benchmark_report`);
* ``python -m mission.benchmark`` is the command line (:mod:`mission.cli.benchmark`).

Importing the package is cheap (the scenario imports :mod:`.config`); the rest is imported on
first use of a name below.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the names as mypy and editors see them (typed); at run time each loads on first use
    from .config import BenchmarkConfig as BenchmarkConfig
    from .config import StartDistribution as StartDistribution
    from .job import (
        benchmark_job as benchmark_job,
    )
    from .tables import (
        auc_table as auc_table,
    )
    from .trials import TRIAL_COLUMNS as TRIAL_COLUMNS
    from .trials import draw_start as draw_start
    from .trials import draw_trials as draw_trials
    from .trials import run_benchmark as run_benchmark
    from .trials import run_trials_with as run_trials_with
    from .trials import trial_rng as trial_rng

_EXPORTS = {
    "BenchmarkConfig": "config",
    "StartDistribution": "config",
    "TRIAL_COLUMNS": "trials",
    "draw_start": "trials",
    "draw_trials": "trials",
    "run_benchmark": "trials",
    "run_trials_with": "trials",
    "trial_rng": "trials",
    "auc_table": "tables",
    "benchmark_job": "job",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS, globals())
