"""The benchmark's outputs: ``trials.csv``, ``auc.csv``, the modified ROC, a scatter of the trials, ``report.html``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from . import fmt
from .files import save_figure, write_csv
from .html import Page
from .provenance import write_provenance
from .roc import controller_label, plot_roc_curves

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["plot_roc", "plot_trials", "trials_display", "write_benchmark", "write_benchmark_page"]

TRIAL_COLUMNS = (
    "controller",
    "trial",
    "start_r_um",
    "start_z_um",
    "aligned",
    "time_to_align_s",
    "final_efficiency",
    "moves",
    "measurements",
    "measure_s",
    "move_s",
)


def plot_roc(trials: pd.DataFrame, out: Path, horizon_s: float = 3600.0, title: str = "") -> Path:
    """A(t) of every controller over 0-T minutes on one axes, the oracle dashed (paper Fig. 1)."""
    curves = [
        (name, g["time_to_align_s"].to_numpy(dtype=float), {"lw": 1.8} if name != "oracle" else {}) for name, g in trials.groupby("controller", sort=False)
    ]
    return plot_roc_curves(curves, out, horizon_s, title or "Modified ROC (paper, Fig. 1)", ylabel="A(t): share of trials aligned within t")


def start_distance_um(trials: pd.DataFrame, optimum_z_um: float) -> tuple[np.ndarray, np.ndarray]:
    """Lateral and axial distance of each trial's start point from that trial's optimum [µm]."""
    x = trials.start_r_um * np.cos(trials.start_theta_rad)
    y = trials.start_r_um * np.sin(trials.start_theta_rad)
    lateral = np.hypot(x - trials.optimum_dx_um, y - trials.optimum_dy_um)
    axial = np.abs(trials.start_z_um - (optimum_z_um + trials.optimum_dz_um))
    return lateral.to_numpy(float), axial.to_numpy(float)


def plot_trials(trials: pd.DataFrame, out: Path, optimum_z_um: float, horizon_s: float, title: str) -> Path:
    """Time to align against the start point's distance from the optimum, every controller on the same axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    top = horizon_s / 60 * 1.04
    k = 0
    for name, g in trials.groupby("controller", sort=False):
        color = "k" if name == "oracle" else f"C{k % 10}"
        k += name != "oracle"
        lateral, axial = start_distance_um(g, optimum_z_um)
        t = g.time_to_align_s.to_numpy(float) / 60
        ok = np.isfinite(t)
        for ax, d in zip(axes, (lateral, axial), strict=True):
            ax.scatter(d[ok], t[ok], s=16, color=color, alpha=0.7, label=controller_label(name) if ax is axes[0] else None)
            if (~ok).any():
                ax.scatter(d[~ok], np.full((~ok).sum(), top), marker="x", s=22, color=color)
    axes[0].set(xlabel="lateral distance of the start from the optimum [µm]", ylabel="time to align [min]")
    axes[1].set(xlabel="axial distance of the start from the optimum [µm]")
    for ax in axes:
        ax.axhline(horizon_s / 60, color="grey", ls=":", lw=1)
        ax.set_ylim(0, top * 1.03)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=max(1, min(3, len(labels))), fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return save_figure(out, fig)


def trials_display(trials: pd.DataFrame, limit: int = 60) -> pd.DataFrame:
    """The first ``limit`` trials of each controller with the columns a reader checks."""
    cols = [c for c in TRIAL_COLUMNS if c in trials]
    shown = trials.groupby("controller", sort=False).head(limit)[cols]
    out = fmt.format_table(shown)
    out.columns = [
        fmt.label(c)
        if c not in ("final_efficiency", "measure_s", "move_s")
        else {"final_efficiency": "final coupling η", "measure_s": "counting time", "move_s": "moving time"}[c]
        for c in cols
    ]
    return out


def write_benchmark_page(
    out: Path, scenario: Scenario, table: pd.DataFrame, auc: pd.DataFrame, seed: int, figures: list[tuple[Path, str]], wall_s: float | None = None
) -> Path:
    """``report.html`` of a benchmark: what was run, the AUC table, the figures, the first trials."""
    trials = int(table["trial"].nunique()) if len(table) else 0
    prov = out / "provenance.json"
    started = json.loads(prov.read_text()).get("started_utc", "") if prov.exists() else ""
    page = Page(
        f"Alignment benchmark — {scenario.name}",
        "The paper's alignment experiment: every controller starts from the same random start points "
        "(a fixed source, no orbit) and works until it reaches 90 % of the theoretical maximum count rate "
        f"or the {fmt.duration(scenario.benchmark.time_limit_s)} limit.",
    )
    page.meta(
        [
            ("scenario", scenario.name),
            ("controllers", ", ".join(dict.fromkeys(table.controller)) if len(table) else "none"),
            ("trials", f"{trials} start points per controller"),
            ("seed", str(seed)),
            ("horizon T", fmt.duration(scenario.benchmark.time_limit_s)),
            ("run at (UTC)", started.replace("T", " ").replace("+00:00", "") or fmt.MISSING),
            ("wall time", fmt.duration(wall_s) if wall_s is not None else fmt.MISSING),
        ]
    )
    page.heading("Per controller")
    page.table(
        auc,
        "Modified AUC = (1/T) ∫₀ᵀ A(t) dt, equal to the mean over trials of 1 − min(t, T)/T with "
        "unaligned trials counting 0; median and 90th-percentile times count an unaligned trial as "
        "never ('not reached').",
        table_id="auc",
    )
    page.heading("Figures")
    for path, caption in figures:
        page.figure(path, caption)
    page.heading("Trials")
    page.table(
        trials_display(table),
        "The first 60 trials of each controller (all are in trials.csv); start r and z are the stage position the controller started from.",
        table_id="trials",
        formatted=True,
    )
    return page.write(out / "report.html")


def write_benchmark(out: Path, scenario: Scenario, table: pd.DataFrame, auc: pd.DataFrame, argv: list[str], seed: int, **extra: Any) -> list[Path]:
    """Write the benchmark's tables, figures, ``report.html`` and provenance into ``out``; return the files written."""
    from ..scenario import dump_scenario
    from ..source.model import SourceModel

    trials = int(table["trial"].nunique()) if len(table) else 0
    horizon = scenario.benchmark.time_limit_s
    write_provenance(out, dump_scenario(scenario), argv, seed, trials=trials, **extra)
    roc = plot_roc(table, out / "roc.png", horizon, title=f"Modified ROC — {scenario.name}, {trials} trials")
    figures = [
        (
            roc,
            "The modified ROC (the paper's Fig. 1): A(t), the share of trials aligned within t minutes, "
            "every controller on the same axes with its AUC. The oracle (dashed) knows where the optimum is "
            "and pays only for the move and one verification count: a reference, not a controller that "
            "could fly.",
        )
    ]
    files = [write_csv(out / "trials.csv", table), write_csv(out / "auc.csv", auc), roc]
    if len(table) and {"start_theta_rad", "optimum_dx_um"} <= set(table.columns):
        z0 = SourceModel.from_config(scenario.source, scenario.bench).coupling.optimum_z_um
        scatter = plot_trials(table, out / "trials.png", z0, horizon, f"Time to align vs the start point — {scenario.name}")
        figures.append(
            (
                scatter,
                "Each trial's time to align against how far its start point lay from that trial's "
                "optimum, laterally (left) and axially (right), every controller on the same axes; "
                f"crosses on the dotted line: trials that did not align within "
                f"{fmt.duration(horizon)}.",
            )
        )
        files.append(scatter)
    files.append(write_benchmark_page(out, scenario, table, auc, seed, figures, extra.get("wall_s")))
    return files
