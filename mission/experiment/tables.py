"""The benchmark's per-controller table (``auc.csv``), from :func:`mission.metrics.alignment_stats`."""

from __future__ import annotations

import pandas as pd

from ..metrics import alignment_stats

__all__ = ["auc_table"]


def auc_table(trials: pd.DataFrame, horizon_s: float = 3600.0) -> pd.DataFrame:
    """Per controller: trials, modified AUC, aligned share, median and p90 time (+inf when not reached)."""
    rows = []
    for name, g in trials.groupby("controller", sort=False):
        stats = alignment_stats(g["time_to_align_s"].to_numpy(dtype=float), horizon_s)
        rows.append(
            {
                "controller": name,
                "trials": stats.pop("attempts"),
                **stats,
                "mean_moves": float(g["moves"].mean()),
                "mean_measurements": float(g["measurements"].mean()),
            }
        )
    return pd.DataFrame(rows)
