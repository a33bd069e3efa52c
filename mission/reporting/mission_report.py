"""Mission reports: records to tables, timeline plots, ROC curves and a self-contained HTML page."""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..metrics import accuracy_curve, modified_auc
from .files import atomic_write, save_figure, write_csv, write_text

if TYPE_CHECKING:
    from ..engine.orbitdata import OrbitData
    from ..engine.run import MissionResult
    from ..scenario import Scenario

__all__ = ["SUMMARY_COLUMNS", "plot_timeline", "plot_mission_roc", "write_html", "write_timeline", "write_mission_outputs"]

SUMMARY_COLUMNS = ["scenario", "controller", "orbits", "seed", "recalibrations", "aligned_fraction", "roc_auc",
                   "median_time_to_align_s", "uptime", "pass_uptime", "pairs_delivered_in_passes", "alignment_energy_Wh",
                   "heater_energy_Wh", "min_state_of_charge"]


def write_timeline(path: Path, frame: pd.DataFrame) -> Path:
    """Write the sampled timeline as Parquet, atomically."""
    return atomic_write(path, lambda p: frame.to_parquet(p, index=False))


def _shade(ax, intervals, t0, t1, color, label):
    first = True
    for a, b in intervals:
        if b < t0 or a > t1:
            continue
        ax.axvspan(max(a, t0) / 3600, min(b, t1) / 3600, color=color, alpha=0.18, lw=0, label=label if first else None)
        first = False


def plot_timeline(timeline: pd.DataFrame, recal: pd.DataFrame, orbit, controller: str, out: Path,
                  span_s: tuple[float, float] | None = None, title: str = "") -> Path:
    """Temperatures, heater, coupling, pair rate and charge vs time; eclipses and passes shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tl = timeline[timeline.controller == controller]
    t0, t1 = span_s if span_s else (float(tl.time_s.min()), float(tl.time_s.max()))
    tl = tl[(tl.time_s >= t0) & (tl.time_s <= t1)]
    h = tl.time_s / 3600
    fig, axes = plt.subplots(5, 1, figsize=(11, 12), sharex=True)
    axes[0].plot(h, tl.structure_C, label="structure")
    axes[0].plot(h, tl.bench_C, label="optical bench")
    axes[0].set_ylabel("temperature [°C]")
    axes[1].plot(h, tl.oven_C, color="C3", label="crystal oven")
    axes[1].ticklabel_format(axis="y", useOffset=False)
    axes[1].set_ylabel("oven [°C]")
    ax1b = axes[1].twinx()
    ax1b.plot(h, tl.heater_W, color="C4", alpha=0.7, label="heater power")
    ax1b.set_ylabel("heater [W]", color="C4")
    axes[2].plot(h, tl.coupling_efficiency, label="coupling η")
    axes[2].plot(h, tl.pair_rate_rel, label="pair rate / nominal", alpha=0.8)
    axes[2].axhline(0.9, color="grey", ls=":", lw=1, label="90 % (uptime threshold)")
    axes[2].set_ylim(0, 1.05)
    axes[2].set_ylabel("relative")
    off = np.hypot(tl.optimum_dx_um, tl.optimum_dy_um)
    axes[3].plot(h, off, color="C6", label="lateral offset of the optimum")
    axes[3].set_ylabel("offset [µm]")
    ax3b = axes[3].twinx()
    ax3b.plot(h, tl.optimum_dz_um, color="C7", alpha=0.7, label="axial offset")
    ax3b.set_ylabel("axial [µm]", color="C7")
    axes[4].plot(h, tl.state_of_charge, color="C2")
    axes[4].set_ylabel("state of charge")
    axes[4].set_xlabel("mission time [h]")
    for ax in axes:
        _shade(ax, orbit.eclipses, t0, t1, "k", "eclipse")
        _shade(ax, [(p.start_s, p.end_s) for p in orbit.passes], t0, t1, "C1", "ground pass")
    rc = recal[recal.controller == controller] if len(recal) else recal
    first = True
    for _, r in rc.iterrows():
        if r.end_s < t0 or r.start_s > t1:
            continue
        axes[2].axvspan(r.start_s / 3600, r.end_s / 3600, color="C5", alpha=0.35, lw=0, label="recalibration" if first else None)
        first = False
    axes[0].legend(loc="upper left", fontsize=8, ncol=4)
    axes[1].legend(loc="upper left", fontsize=8)
    ax1b.legend(loc="upper right", fontsize=8)
    axes[2].legend(loc="lower left", fontsize=8, ncol=3)
    axes[3].legend(loc="upper left", fontsize=8)
    ax3b.legend(loc="upper right", fontsize=8)
    fig.suptitle(title or f"{controller}: mission timeline")
    fig.tight_layout()
    return save_figure(out, fig)


def plot_mission_roc(recal: pd.DataFrame, out: Path, horizon_s: float = 3600.0, title: str = "") -> Path:
    """A(t) of the mission's recalibrations per controller (the paper's modified ROC)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5))
    grid = np.linspace(0, horizon_s, 721)
    for name, g in recal.groupby("controller", sort=False):
        t = g.time_to_align_s.to_numpy(dtype=float)
        ax.step(grid / 60, accuracy_curve(t, grid), where="post",
                label=f"{name} (AUC {modified_auc(t, horizon_s):.3f}, n={len(t)})",
                **(dict(color="k", ls="--") if name == "oracle" else {}))
    ax.set(xlim=(0, horizon_s / 60), ylim=(0, 1.02), xlabel="alignment time t [min]",
           ylabel="A(t): share of recalibrations aligned within t", title=title or "Modified ROC of the mission's recalibrations")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    return save_figure(out, fig)


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<figure><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}"><figcaption>{html.escape(path.name)}</figcaption></figure>'


def write_html(out: Path, title: str, intro: str, tables: list[tuple[str, pd.DataFrame]], figures: list[Path],
               notes: list[str] | None = None) -> Path:
    """A self-contained report page: tables and embedded PNGs, readable without the code."""
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title>",
        "<style>body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
        "table{border-collapse:collapse;margin:1em 0;font-size:13px}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
        "th{background:#f3f3f3}img{max-width:100%}figure{margin:1.5em 0}figcaption{color:#666;font-size:12px}</style>",
        f"</head><body><h1>{html.escape(title)}</h1><p>{html.escape(intro)}</p>",
    ]
    for name, frame in tables:
        parts.append(f"<h2>{html.escape(name)}</h2>")
        parts.append(frame.to_html(index=False, float_format=lambda v: f"{v:.4g}", border=0))
    for note in notes or []:
        parts.append(f"<p>{html.escape(note)}</p>")
    parts.append("<h2>Figures</h2>")
    parts.extend(_img(p) for p in figures)
    parts.append("</body></html>")
    return write_text(out, "\n".join(parts))


def write_mission_outputs(out: Path, scenario: Scenario, results: list[MissionResult], orbit: OrbitData,
                          figures_too: bool) -> list[Path]:
    """Write a mission run's tables (and, at the end, its figures and ``report.html``) into ``out``.

    Called after each controller finishes with ``figures_too=False`` (so an interrupted run keeps
    what it finished) and once at the end with ``figures_too=True``.
    """
    summary = pd.DataFrame([r.summary for r in results])
    summary = summary[SUMMARY_COLUMNS + [c for c in summary.columns if c not in SUMMARY_COLUMNS]]
    recal = pd.DataFrame([row for r in results for row in r.recalibrations])
    if recal.empty:
        recal = pd.DataFrame(columns=["controller", "orbit", "start_s", "end_s", "trigger", "aligned", "time_to_align_s", "energy_Wh"])
    timeline = pd.DataFrame([{"controller": r.controller, **row} for r in results for row in r.timeline])
    write_csv(out / "summary.csv", summary)
    write_csv(out / "recalibrations.csv", recal)
    write_timeline(out / "timeline.parquet", timeline)
    vib = pd.DataFrame([{"controller": r.controller, **v} for r in results for v in r.vibrations])
    write_csv(out / "vibrations.csv", vib)
    if not figures_too:
        return []
    figs = []
    period = orbit.period_s
    for r in results:
        figs.append(plot_timeline(timeline, recal, orbit, r.controller, out / f"timeline_{r.controller}.png",
                                  title=f"{scenario.name} — {r.controller}: {r.orbits:g} orbits"))
        # The orbit with the most recalibration activity, or the first.
        rc = recal[recal.controller == r.controller]
        k = int(rc.orbit.mode().iloc[0]) if len(rc) else 0
        figs.append(plot_timeline(timeline, recal, orbit, r.controller, out / f"timeline_orbit_{r.controller}.png",
                                  span_s=(k * period, (k + 1) * period), title=f"{scenario.name} — {r.controller}: orbit {k}"))
    if len(recal):
        figs.append(plot_mission_roc(recal, out / "roc.png", scenario.benchmark.time_limit_s,
                                     title=f"Modified ROC of {scenario.name}'s recalibrations"))
    write_html(out / "report.html", f"mission report — {scenario.name}", scenario.description.strip(),
               [("Summary", summary), ("Recalibrations", recal.head(200))], figs,
               notes=["uptime: share of mission time with the delivered pair rate >= 90 % of nominal (oven at its set "
                      "point, perfect alignment); pass_uptime: the same over ground passes only; roc_auc: the paper's "
                      "modified AUC over each recalibration's alignment time (controller working time, 60 min horizon)."])
    return figs
