"""The modified ROC (paper, Fig. 1): A(t), the share of attempts aligned within t, one curve per controller.

One drawing for the benchmark, the mission's recalibrations and the comparison of two runs.
The oracle knows where the optimum is and pays only for moving there and one verification
count; it is drawn dashed and labelled as that reference, not as a controller.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..metrics import accuracy_curve, modified_auc
from .files import save_figure

__all__ = ["ORACLE_LABEL", "controller_label", "draw_roc", "plot_roc_curves"]

ORACLE_LABEL = "oracle (knows the optimum: moves there, verifies once)"


def controller_label(name: str) -> str:
    """The legend text of a controller: the oracle says what it is."""
    return ORACLE_LABEL if name == "oracle" else name


def draw_roc(ax, times_s, horizon_s: float, name: str, n_label: bool = True, **style: Any) -> None:
    """One A(t) step curve on ``ax`` with its AUC (and count) in the legend label."""
    t = np.asarray(times_s, dtype=float)
    grid = np.linspace(0.0, horizon_s, 721)
    if name == "oracle":
        style = {"color": "k", "ls": "--", "lw": 1.2, **style}
    label = f"{controller_label(name)}: AUC {modified_auc(t, horizon_s):.3f}" + (f", n = {t.size}" if n_label else "")
    ax.step(grid / 60.0, accuracy_curve(t, grid), where="post", label=style.pop("label", label), **style)


def plot_roc_curves(
    curves: Sequence[tuple[str, np.ndarray, dict]], out: Path, horizon_s: float, title: str, ylabel: str = "A(t): share aligned within t"
) -> Path:
    """Draw ``(name, times_s, style)`` curves on one axes, the legend below the plot (never over a curve)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5.2))
    for name, times, style in curves:
        draw_roc(ax, times, horizon_s, name, **dict(style))
    ax.set(xlim=(0, horizon_s / 60), ylim=(0, 1.02), xlabel="alignment time t [min]", ylabel=ylabel, title=title)
    ax.grid(alpha=0.3)
    if curves:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=1 if len(curves) > 3 else len(curves), fontsize=9, frameon=False)
    fig.tight_layout()
    return save_figure(out, fig)
