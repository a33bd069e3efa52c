"""The benchmark's outputs: ``trials.csv``, ``auc.csv``, the modified ROC plot and provenance."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from ..metrics import accuracy_curve, modified_auc
from .files import save_figure, write_csv
from .provenance import write_provenance

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["plot_roc", "write_benchmark"]


def plot_roc(trials: pd.DataFrame, out: Path, horizon_s: float = 3600.0, title: str = "") -> Path:
    """A(t) of every controller over 0-T minutes, the oracle dashed (paper Fig. 1)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grid = np.linspace(0, horizon_s, 721)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for name, g in trials.groupby("controller", sort=False):
        a = accuracy_curve(g["time_to_align_s"], grid)
        auc = modified_auc(g["time_to_align_s"], horizon_s)
        style: dict[str, Any] = dict(color="k", ls="--", lw=1.2) if name == "oracle" else dict(lw=1.8)
        ax.step(grid / 60, a, where="post", label=f"{name} (AUC {auc:.3f})", **style)
    ax.set(xlim=(0, horizon_s / 60), ylim=(0, 1.02), xlabel="calibration time threshold t [min]",
           ylabel="A(t): share of trials aligned within t", title=title or "Modified ROC (paper, Fig. 1)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    return save_figure(out, fig)


def write_benchmark(out: Path, scenario: Scenario, table: pd.DataFrame, auc: pd.DataFrame, argv: list[str],
                    seed: int, **extra: Any) -> list[Path]:
    """Write the benchmark's tables, plot and provenance into ``out``; return the files written."""
    from ..scenario import dump_scenario

    trials = int(table["trial"].nunique()) if len(table) else 0
    files = [write_csv(out / "trials.csv", table), write_csv(out / "auc.csv", auc),
             plot_roc(table, out / "roc.png", scenario.benchmark.time_limit_s,
                      title=f"Modified ROC — {scenario.name}, {trials} trials")]
    write_provenance(out, dump_scenario(scenario), argv, seed, trials=trials, **extra)
    return files
