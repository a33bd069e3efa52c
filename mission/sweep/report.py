"""The sweep's report: metrics against each swept parameter, ROC curves side by side, ``report.html``."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from ..files import save_figure
from ..metrics import accuracy_curve, modified_auc
from ..reporting.mission_report import write_html
from .stats import METRICS

__all__ = ["plot_metrics", "plot_metrics_vs", "plot_rocs", "write_report", "display_comparison"]

LABELS = {
    "alignment_auc": "modified AUC of the recalibrations' alignment times",
    "uptime": "uptime",
    "pass_uptime": "uptime during passes",
    "alignment_Wh_per_orbit": "alignment energy [Wh/orbit]",
    "heater_Wh_per_orbit": "heater energy [Wh/orbit]",
    "recal_per_orbit": "recalibrations per orbit",
}
MAX_ROC_PANELS = 16


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _style(name: str) -> dict:
    return dict(color="k", ls="--") if name == "oracle" else {}


def _yerr(g: pd.DataFrame, metric: str) -> np.ndarray:
    est, lo, hi = g[metric].to_numpy(float), g[f"{metric}_lo"].to_numpy(float), g[f"{metric}_hi"].to_numpy(float)
    return np.nan_to_num(np.vstack([est - lo, hi - est]), nan=0.0)


def plot_metrics(comp: pd.DataFrame, out: Path, title: str) -> Path:
    """Each metric per controller with its confidence interval (a sweep without a grid)."""
    plt = _plt()
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    names = list(dict.fromkeys(comp.controller))
    for ax, metric in zip(axes.flat, METRICS):
        x = np.arange(len(names))
        g = comp.set_index("controller").loc[names].reset_index()
        ax.errorbar(x, g[metric], yerr=_yerr(g, metric), fmt="o", capsize=5)
        ax.set_xticks(x, names)
        ax.set_title(LABELS[metric], fontsize=10)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return save_figure(out, fig)


def plot_metrics_vs(comp: pd.DataFrame, axis: str, others: list[str], out: Path, title: str) -> Path:
    """Each metric against one swept parameter, a line per controller (and per value of the other axes)."""
    plt = _plt()
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    values = list(dict.fromkeys(comp[axis].tolist()))
    numeric = all(isinstance(v, (int, float, np.number)) and not isinstance(v, (bool, np.bool_)) and v is not None and np.isfinite(v) for v in values)
    pos = {v: (float(v) if numeric else i) for i, v in enumerate(values)}
    keys = ["controller"] + others
    names = list(dict.fromkeys(comp.controller))
    combos: list[tuple] = []
    for ax, metric in zip(axes.flat, METRICS):
        for key, g in comp.groupby(keys, sort=False, dropna=False):
            key = key if isinstance(key, tuple) else (key,)
            if key[1:] not in combos:
                combos.append(key[1:])
            k = combos.index(key[1:])
            label = key[0] + "".join(f", {o}={v}" for o, v in zip(others, key[1:]))
            color = "k" if key[0] == "oracle" else f"C{names.index(key[0])}"
            x = [pos[v] for v in g[axis]]
            ax.errorbar(
                x, g[metric], yerr=_yerr(g, metric), marker="osD^v<>"[k % 7], ls=["-", "--", ":", "-."][k % 4], capsize=4, color=color, label=label, alpha=0.85
            )
        if not numeric:
            ax.set_xticks(range(len(values)), [str(v) for v in values])
        ax.set_xlabel(axis)
        ax.set_title(LABELS[metric], fontsize=10)
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return save_figure(out, fig)


def plot_rocs(recal: pd.DataFrame, variants: list[dict], horizons: dict[int, float], controllers: list[str], out: Path, title: str) -> Path:
    """The modified ROC of each variant's recalibrations, the controllers overlaid, variants side by side."""
    plt = _plt()
    shown = variants[:MAX_ROC_PANELS]
    ncols = min(4, len(shown))
    nrows = -(-len(shown) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols + 1, 3.6 * nrows + 0.6), squeeze=False, sharey=True)
    for ax, v in zip(axes.flat, shown):
        horizon = horizons[v["variant"]]
        grid = np.linspace(0, horizon, 721)
        sub = recal[recal.variant == v["variant"]] if len(recal) else recal
        for name in controllers:
            t = sub[sub.controller == name].time_to_align_s.to_numpy(dtype=float) if len(sub) else np.array([])
            if t.size == 0:
                continue
            ax.step(grid / 60, accuracy_curve(t, grid), where="post", label=f"{name} (AUC {modified_auc(t, horizon):.3f}, n={t.size})", **_style(name))
        vals = "\n".join(f"{k}={val}" for k, val in v["values"].items())
        ax.set(xlim=(0, horizon / 60), ylim=(0, 1.02), xlabel="alignment time t [min]", title=vals or "all tasks")
        ax.title.set_fontsize(9)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="lower right", fontsize=7)
        else:
            ax.text(0.5, 0.5, "no recalibrations", ha="center", va="center", transform=ax.transAxes, color="grey")
    for ax in axes[:, 0]:
        ax.set_ylabel("A(t): share aligned within t")
    for ax in list(axes.flat)[len(shown) :]:
        ax.set_visible(False)
    extra = f" (first {MAX_ROC_PANELS} of {len(variants)} variants)" if len(variants) > len(shown) else ""
    fig.suptitle(title + extra)
    fig.tight_layout()
    return save_figure(out, fig)


def display_comparison(comp: pd.DataFrame, values: list[str]) -> pd.DataFrame:
    """The comparison as text cells: ``estimate [low, high]``."""

    def cell(est, lo, hi):
        if not np.isfinite(est):
            return "n/a"
        return f"{est:.4g}" + (f" [{lo:.4g}, {hi:.4g}]" if np.isfinite(lo) else "")

    out = comp[["controller"] + values + ["seeds", "segments", "orbits"]].copy()
    for m in METRICS:
        out[m] = [cell(*t) for t in zip(comp[m], comp[f"{m}_lo"], comp[f"{m}_hi"])]
    return out


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]+", "_", name).strip("_")


def write_report(
    out: Path, manifest: dict, comp: pd.DataFrame, seeds: pd.DataFrame, recal: pd.DataFrame, values: list[str], horizons: dict[int, float], level: float = 0.95
) -> list[Path]:
    """All figures and ``report.html``; returns the figures."""
    scenario = manifest["scenario"]
    name = scenario["name"]
    controllers = manifest["controllers"]
    figs = []
    if len(comp):
        if values:
            for axis in values:
                others = [v for v in values if v != axis]
                figs.append(
                    plot_metrics_vs(
                        comp, axis, others, out / f"metrics_vs_{_safe(axis)}.png", f"{name}: metrics against {axis} (mean, {level:.0%} bootstrap CI)"
                    )
                )
        else:
            figs.append(plot_metrics(comp, out / "metrics.png", f"{name}: metrics per controller (mean, {level:.0%} bootstrap CI over seeds and segments)"))
    if len(recal):
        figs.append(plot_rocs(recal, manifest["variants"], horizons, controllers, out / "roc.png", f"Modified ROC of {name}'s recalibrations"))
    n_tasks = len(manifest["tasks"])
    chunk = manifest["chunk_orbits"]
    how = "as one continuous mission each" if chunk is None else f"cut into independent segments of {chunk:g} orbits, each from the initial state"
    intro = (
        f"{scenario.get('description', '').strip()} Sweep: {len(manifest['variants'])} variant(s) x "
        f"{len(controllers)} controller(s) x {manifest['seeds']} seed(s) x {manifest['orbits']:g} orbits, {how}: "
        f"{n_tasks} tasks (base seed {manifest['base_seed']})."
    )
    notes = [
        f"Each cell: the pooled estimate over the tasks (seeds x segments) and its {level:.0%} percentile-bootstrap "
        "interval, resampling whole tasks. alignment_auc pools every recalibration (the paper's modified AUC, 60 min "
        "horizon); uptime and pass_uptime are time-weighted; energies are per orbit.",
        (
            "Continuous missions: each task flies the whole mission, carrying its thermal, power, alignment and mount state from start to end."
            if chunk is None
            else f"Independent segments: each task is a mission of {chunk:g} orbits starting at its place in the orbit (same "
            "geometry, seasons and passes as a continuous run) from the scenario's initial state (oven, battery, a freshly "
            "aligned fibre, a mount at rest); the state does not carry over between segments."
        ),
        (
            "Every controller and variant of a (seed, segment) faces the same disturbances: each source (creep, each "
            "event kind, monitor and alignment counts) draws from its own named stream of the seed."
        ),
    ]
    write_html(
        out / "report.html",
        f"sweep report — {name}",
        intro,
        [("Comparison (per variant and controller)", display_comparison(comp, values) if len(comp) else comp), ("Per seed (segments pooled)", seeds.head(500))],
        figs,
        notes=notes,
    )
    return figs
