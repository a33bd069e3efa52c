"""Sweeps: one pure function, (variant, controller, seed, segment) -> records, mapped over an executor.

* :mod:`.config` — the ``sweep:`` scenario section (grid of dotted paths and values).
* :mod:`.tasks` — the plan (variants, segments, seeds) and the task function a worker runs.
* :mod:`.executor` — a local process pool, a Dask cluster or in-process; retries lost tasks.
* :mod:`.store` — the run folder: manifest, one Parquet file per finished task, resume.
* :mod:`.stats` — tables per seed and per variant x controller, bootstrap confidence intervals.
* :mod:`.report` — plots against the swept parameters, ROC curves, ``report.html``.
* :mod:`.runner` — :func:`run_sweep`, what ``python -m mission.run`` calls with sweep options.

Importing this package is cheap (the scenario schema imports :mod:`.config`).
"""

from __future__ import annotations

__all__ = ["run_sweep"]


def __getattr__(name: str):
    if name == "run_sweep":
        from .runner import run_sweep

        return run_sweep
    raise AttributeError(name)
