"""The alignment metrics, one definition each: the paper's modified ROC and AUC, and time quantiles.

``A(t)`` is the share of attempts aligned within time ``t``; ``AUC = (1/T) int_0^T A(t) dt``
with ``T`` = 60 min (paper, Results, Eq. 1, and Supplementary Note 3). Integrating the step
function exactly gives the closed form used here, ``AUC = mean_j (1 - min(t_j, T)/T)`` with
unaligned attempts contributing 0 (DESIGN.md, "The metric"): no grid, no quadrature error.

The median and the 90th percentile of the time to align are read off the same curve: an
attempt that never aligned counts as never (+inf), so when more than half the attempts fail
the median is +inf, not NaN and not the median of the lucky ones. Every table (benchmark
``auc.csv``, mission ``summary.csv``, sweeps, training evaluations) uses
:func:`alignment_stats` and its column names.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

__all__ = ["modified_auc", "accuracy_curve", "time_quantile", "alignment_stats", "STAT_COLUMNS", "UPTIME_THRESHOLD"]

#: The columns :func:`alignment_stats` returns, one name per quantity.
#: The source is "up" while the pair rate it delivers into the fibre is at least this share of nominal
#: (the nominal temperature's brightness at perfect coupling): uptime, pass uptime and the reports' 90 % line.
UPTIME_THRESHOLD = 0.9

STAT_COLUMNS = ("attempts", "auc", "aligned_fraction", "median_time_to_align_s", "p90_time_to_align_s")


def _times(time_to_align_s: Iterable[float | None] | np.ndarray) -> np.ndarray:
    t = np.asarray(list(time_to_align_s) if not isinstance(time_to_align_s, np.ndarray) else time_to_align_s, dtype=float)  # NaN (or None) = not aligned
    return np.where(np.isfinite(t), t, np.inf)


def modified_auc(time_to_align_s, horizon_s: float = 3600.0) -> float:
    """The modified AUC over ``[0, horizon_s]`` of attempts' alignment times (NaN = not aligned)."""
    t = _times(time_to_align_s)
    if t.size == 0:
        return float("nan")
    return float(np.mean(1.0 - np.minimum(t, horizon_s) / horizon_s))


def accuracy_curve(time_to_align_s, grid_s) -> np.ndarray:
    """``A(t)``: the share of attempts aligned strictly before each time in ``grid_s``."""
    t = np.sort(_times(time_to_align_s))
    grid = np.asarray(grid_s, dtype=float)
    return np.searchsorted(t, grid, side="left") / max(t.size, 1)


def time_quantile(time_to_align_s, q: float, horizon_s: float = np.inf) -> float:
    """The ``q``-quantile of the time to align, unaligned attempts (and those past ``horizon_s``) = +inf.

    The lower empirical quantile (the smallest time ``t`` with ``A(t) >= q``), so that it is a time
    some attempt actually took, or +inf. NaN only for no attempts at all.
    """
    t = np.sort(_times(time_to_align_s))
    if t.size == 0:
        return float("nan")
    t = np.where(t <= horizon_s, t, np.inf)
    k = int(np.ceil(q * t.size)) - 1
    return float(t[min(max(k, 0), t.size - 1)])


def alignment_stats(time_to_align_s, horizon_s: float = 3600.0) -> dict[str, float]:
    """The row every report shows for a set of attempts: count, AUC, aligned share, median, p90."""
    t = _times(time_to_align_s)
    n = int(t.size)
    if n == 0:
        return {
            "attempts": 0,
            "auc": float("nan"),
            "aligned_fraction": float("nan"),
            "median_time_to_align_s": float("nan"),
            "p90_time_to_align_s": float("nan"),
        }
    return {
        "attempts": n,
        "auc": modified_auc(t, horizon_s),
        "aligned_fraction": float(np.mean(t <= horizon_s)),
        "median_time_to_align_s": time_quantile(t, 0.5, horizon_s),
        "p90_time_to_align_s": time_quantile(t, 0.9, horizon_s),
    }
