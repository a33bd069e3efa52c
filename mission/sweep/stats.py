"""The tables of a sweep, and bootstrap confidence intervals over seeds and segments.

Every metric of a (variant, controller) is a ratio of sums over its tasks (seed x segment),
so pooling segments gives what one long run would report:

=====================  ==========================================  ==================
metric                 numerator (per task)                        denominator
=====================  ==========================================  ==================
alignment_auc                AUC x recalibrations (closed form, summed)  recalibrations
uptime                 uptime x duration                           duration [s]
pass_uptime            pass uptime x pass time                     pass time [s]
alignment_Wh_per_orbit alignment energy [Wh]                       orbits
heater_Wh_per_orbit    heater energy [Wh]                          orbits
recal_per_orbit        recalibrations                              orbits
=====================  ==========================================  ==================

The confidence interval is the percentile bootstrap of that ratio, resampling whole tasks
(a task's recalibrations stay together: they share its orbit, seed and drift), with a
random stream fixed by the base seed, the variant and the controller, so the tables are
reproducible to the bit.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..metrics import alignment_stats

__all__ = ["METRICS", "bootstrap_ratio", "sort_tasks", "sort_recalibrations", "per_seed", "comparison", "value_columns"]

#: The compared metrics: name -> (numerator, denominator) of per-task columns.
METRICS = {
    "alignment_auc": ("_auc_sum", "recalibrations"),
    "uptime": ("_up_s", "duration_s"),
    "pass_uptime": ("_pass_up_s", "pass_time_s"),
    "alignment_Wh_per_orbit": ("alignment_energy_Wh", "orbits"),
    "heater_Wh_per_orbit": ("heater_energy_Wh", "orbits"),
    "recal_per_orbit": ("recalibrations", "orbits"),
}


def bootstrap_ratio(num, den, rng: np.random.Generator, n_boot: int = 2000, level: float = 0.95) -> tuple[float, float, float]:
    """``sum(num) / sum(den)`` and its percentile-bootstrap interval, resampling the units (rows).

    Returns:
        ``(estimate, low, high)``; the interval is NaN with fewer than two units.
    """
    num = np.asarray(num, dtype=float)
    den = np.asarray(den, dtype=float)
    total = den.sum()
    est = float(num.sum() / total) if total > 0 else float("nan")
    n = num.size
    if n < 2 or not np.isfinite(est):
        return est, float("nan"), float("nan")
    ratios = np.empty(n_boot)
    block = max(1, 2_000_000 // n)  # cap the index matrix near 16 MB
    for a in range(0, n_boot, block):
        idx = rng.integers(0, n, size=(min(block, n_boot - a), n))
        d = den[idx].sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratios[a : a + len(idx)] = np.where(d > 0, num[idx].sum(axis=1) / d, np.nan)
    tail = 100 * (1 - level) / 2
    lo, hi = np.nanpercentile(ratios, [tail, 100 - tail])
    return est, float(lo), float(hi)


def value_columns(manifest: dict) -> list[str]:
    """The swept fields (columns of every table), in grid order."""
    return [axis["path"] for axis in manifest["scenario"]["sweep"]["grid"]]


def _order(frame: pd.DataFrame, controllers: list[str]) -> pd.Series:
    return frame["controller"].map({c: i for i, c in enumerate(controllers)})


def sort_tasks(frame: pd.DataFrame, controllers: list[str]) -> pd.DataFrame:
    """Task rows in the order of the task identity (variant, controller as given, seed, segment)."""
    if frame.empty:
        return frame
    key = frame.assign(_c=_order(frame, controllers))
    return key.sort_values(["variant", "_c", "seed_index", "segment"], kind="stable").drop(columns="_c").reset_index(drop=True)


def sort_recalibrations(frame: pd.DataFrame, controllers: list[str]) -> pd.DataFrame:
    """Recalibrations by task identity, then time."""
    if frame.empty:
        return frame
    key = frame.assign(_c=_order(frame, controllers))
    cols = ["variant", "_c", "seed_index", "segment", "start_s"]
    return key.sort_values(cols, kind="stable").drop(columns="_c").reset_index(drop=True)


def _with_sums(tasks: pd.DataFrame) -> pd.DataFrame:
    auc = tasks["alignment_auc"].fillna(0.0) * tasks["recalibrations"]
    pu = tasks["pass_uptime"].fillna(0.0) * tasks["pass_time_s"]
    return tasks.assign(_auc_sum=auc, _up_s=tasks["uptime"] * tasks["duration_s"], _pass_up_s=pu)


def _ratio(g: pd.DataFrame, metric: str) -> float:
    num, den = METRICS[metric]
    d = g[den].sum()
    return float(g[num].sum() / d) if d > 0 else float("nan")


def _recal_stats(recal: pd.DataFrame) -> dict:
    """The aligned share and the median time to align of pooled recalibrations (:func:`mission.metrics.alignment_stats`)."""
    stats = alignment_stats(recal["time_to_align_s"].to_numpy(dtype=float) if len(recal) else np.array([]))
    return {"aligned_fraction": stats["aligned_fraction"], "median_time_to_align_s": stats["median_time_to_align_s"]}


def per_seed(tasks: pd.DataFrame, recal: pd.DataFrame, values: list[str]) -> pd.DataFrame:
    """One row per (variant, controller, seed replicate), its segments pooled (the sweep's ``summary.csv``)."""
    if tasks.empty:
        return pd.DataFrame()
    tasks = _with_sums(tasks)
    keys = ["variant", "controller", "seed_index"]
    groups = recal.groupby(keys, sort=False) if len(recal) else None
    rows = []
    for key, g in tasks.groupby(keys, sort=False):
        r = groups.get_group(key) if groups is not None and key in groups.groups else recal.iloc[0:0]
        first = g.iloc[0]
        row = {
            "scenario": first["scenario"],
            "variant": key[0],
            **{v: first[v] for v in values},
            "controller": key[1],
            "seed_index": key[2],
            "segments": len(g),
            "orbits": float(g["orbits"].sum()),
            "recalibrations": int(g["recalibrations"].sum()),
            **_recal_stats(r),
            "alignment_auc": _ratio(g, "alignment_auc"),
            "uptime": _ratio(g, "uptime"),
            "pass_uptime": _ratio(g, "pass_uptime"),
            "pass_time_s": float(g["pass_time_s"].sum()),
            "pairs_delivered_in_passes": float(g["pairs_delivered_in_passes"].sum()),
        }
        for col in ("alignment_energy_Wh", "heater_energy_Wh", "energy_deficit_Wh"):
            row[col] = float(g[col].sum())
        row["min_state_of_charge"] = float(g["min_state_of_charge"].min())
        row["vibration_events"] = int(g["vibration_events"].sum())
        rows.append(row)
    return pd.DataFrame(rows)


def comparison(tasks: pd.DataFrame, values: list[str], base_seed: int, controllers: list[str], n_boot: int = 2000, level: float = 0.95) -> pd.DataFrame:
    """One row per (variant, controller): each metric with its bootstrap interval over seeds and segments."""
    if tasks.empty:
        return pd.DataFrame()
    tasks = _with_sums(tasks)
    rows = []
    for (variant, controller), g in tasks.groupby(["variant", "controller"], sort=False):
        first = g.iloc[0]
        row = {
            "variant": variant,
            **{v: first[v] for v in values},
            "controller": controller,
            "seeds": int(g["seed_index"].nunique()),
            "segments": len(g),
            "orbits": float(g["orbits"].sum()),
        }
        for i, (metric, (num, den)) in enumerate(METRICS.items()):
            rng = np.random.default_rng(np.random.SeedSequence(base_seed, spawn_key=(1_000_003, int(variant), controllers.index(controller), i)))
            est, lo, hi = bootstrap_ratio(g[num].to_numpy(), g[den].to_numpy(), rng, n_boot, level)
            row.update({metric: est, f"{metric}_lo": lo, f"{metric}_hi": hi})
        rows.append(row)
    return pd.DataFrame(rows)
