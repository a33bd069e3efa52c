"""Mission reports' parts: the summary and recalibration displays, the ROC figure, the HTML writer.

:func:`mission.reporting.mission_page.write_mission_outputs` (called by ``mission run`` after each
controller, tables only, so an interrupted run keeps what it finished, and once at the end with the
figures and the page) builds on them. The page (:mod:`.html`) shows numbers with units (:mod:`.fmt`), UTC beside mission time,
one figure per subject with every controller on the same axes, and captions that say what
each figure shows.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from . import fmt
from .files import atomic_write
from .html import Page
from .roc import plot_roc_curves

if TYPE_CHECKING:
    pass

__all__ = ["SUMMARY_COLUMNS", "SUMMARY_ROWS", "plot_mission_roc", "summary_display", "recalibrations_display", "write_html", "write_timeline"]

SUMMARY_COLUMNS = [
    "scenario",
    "controller",
    "orbits",
    "seed",
    "recalibrations",
    "aligned_fraction",
    "alignment_auc",
    "median_time_to_align_s",
    "uptime",
    "pass_uptime",
    "pairs_delivered_in_passes",
    "secure_bits_per_day",
    "secure_bits_asymptotic_per_day",
    "alignment_energy_Wh",
    "heater_energy_Wh",
    "min_state_of_charge",
]

#: The summary as the page shows it: one row per quantity, one column per controller.
SUMMARY_ROWS = (
    "recalibrations",
    "aligned_fraction",
    "handed_on_fraction",
    "alignment_auc",
    "median_time_to_align_s",
    "uptime",
    "pass_uptime",
    "pass_time_s",
    "pairs_delivered_in_passes",
    "secure_bits_per_day",
    "secure_bits_asymptotic_per_day",
    "alignment_energy_Wh",
    "heater_energy_Wh",
    "energy_deficit_Wh",
    "min_state_of_charge",
    "vibration_events",
)

SUMMARY_NOTES = (
    "uptime: share of mission time with the delivered pair rate ≥ 90 % of nominal (oven at its set point, perfect "
    "alignment); uptime during passes: the same over ground passes only.",
    "secure key per day: BBM92 over the link of each pass (link: section; docs/key.md), the finite-size key of each "
    "pass as one block (Tomamichel et al. 2012) summed and scaled to 86 400 s; the asymptotic one (Ma, Fung & Lo "
    "2007) beside it. Computed from the engine's pair rate at every step in a pass.",
    "modified AUC of alignment times: the paper's AUC = (1/T) ∫ A(t) dt over T = 60 min, where A(t) is the share of "
    "recalibrations aligned within t of controller working time (not a classifier's ROC AUC).",
)

# Default captions for figures handed to write_html as bare paths (the sweep report's), by file stem.
_STEM_CAPTIONS = {
    "roc": "Modified ROC of the recalibrations: A(t), the share aligned within t minutes of controller working "
    "time, every controller on the same axes (one panel per variant); the oracle (dashed) knows the optimum.",
    "metrics": "Each metric per controller: the pooled estimate over seeds and segments with its bootstrap confidence interval.",
}


def write_timeline(path: Path, frame: pd.DataFrame) -> Path:
    """Write the sampled timeline as Parquet, atomically."""
    return atomic_write(path, lambda p: frame.to_parquet(p, index=False))


def plot_mission_roc(recal: pd.DataFrame, out: Path, horizon_s: float = 3600.0, title: str = "") -> Path:
    """A(t) of the mission's recalibrations, every controller on one axes (the paper's modified ROC)."""
    curves: list[tuple[str, np.ndarray, dict]] = [(name, g.time_to_align_s.to_numpy(dtype=float), {}) for name, g in recal.groupby("controller", sort=False)]
    return plot_roc_curves(
        curves, out, horizon_s, title or "Modified ROC of the mission's recalibrations", ylabel="A(t): share of recalibrations aligned within t"
    )


def _default_caption(path: Path) -> str:
    stem = Path(path).stem
    if stem in _STEM_CAPTIONS:
        return _STEM_CAPTIONS[stem]
    if stem.startswith("metrics_vs_"):
        return f"Each metric against the swept parameter {stem[len('metrics_vs_') :]}, one line per controller, with bootstrap confidence intervals."
    return stem.replace("_", " ")


def write_html(
    out: Path,
    title: str,
    intro: str,
    tables: Sequence[tuple],
    figures: Sequence,
    notes: list[str] | None = None,
    *,
    captions: dict[str, str] | None = None,
    meta: Sequence[tuple[str, str]] = (),
) -> Path:
    """A self-contained report page: formatted tables in their own boxes, embedded PNGs with captions.

    Args:
        out: the HTML file.
        title, intro: the page's heading and first paragraph.
        tables: ``(heading, frame)`` or ``(heading, frame, caption)``; numeric cells are formatted
            with units by column name (:func:`mission.reporting.fmt.format_table`), text cells kept.
        figures: PNG paths, or ``(path, caption)``; a bare path's caption comes from ``captions``
            (by file name) or a default for the figure kinds the reports draw.
        notes: paragraphs after the tables.
        captions: file name -> caption, for bare paths.
        meta: ``(fact, value)`` pairs shown under the intro (scenario, span, seed ...).
    """
    page = Page(title, intro)
    if meta:
        page.meta(meta)
    for item in tables:
        name, frame = item[0], item[1]
        page.heading(name)
        page.table(frame, item[2] if len(item) > 2 else "")
    for note in notes or []:
        page.paragraph(note)
    if figures:
        page.heading("Figures")
    for item in figures:
        path, caption = item if isinstance(item, tuple) else (item, (captions or {}).get(Path(item).name))
        page.figure(Path(path), caption or _default_caption(Path(path)))
    return page.write(out)


def summary_display(summary: pd.DataFrame, rows: Sequence[str] = SUMMARY_ROWS) -> pd.DataFrame:
    """The summary transposed for reading: a row per quantity (label with unit), a column per controller."""
    shown = [c for c in rows if c in summary]
    body = {"quantity": [fmt.label(c) for c in shown]}
    cells = {c: fmt.format_column(c, summary[c].tolist()) for c in shown}  # one unit per quantity, across controllers
    for i, name in enumerate(summary.controller):
        body[str(name)] = [cells[c][i] for c in shown]
    return pd.DataFrame(body)


def recalibrations_display(recal: pd.DataFrame, start: datetime | None, limit: int = 200) -> pd.DataFrame:
    """The recalibrations with UTC and mission time of their start, their length and outcome."""
    r = recal.head(limit)
    shown = pd.DataFrame(
        {
            "controller": r.controller.astype(str),
            "orbit": [str(int(v)) for v in r.orbit],
            "start (UTC)": [fmt.utc(start, t) for t in r.start_s],
            "mission time": [fmt.mission_time(t) for t in r.start_s],
            "length": fmt.durations([b - a for a, b in zip(r.start_s, r.end_s, strict=True)]),
            "trigger": r.trigger.astype(str),
            "aligned": ["yes" if v else "no" for v in r.aligned],
            "time to align": fmt.durations(r.time_to_align_s.tolist()),
            "energy": fmt.energies(r.energy_Wh.tolist()),
        }
    )
    if "start_efficiency" in r and "final_efficiency" in r:
        shown["coupling η before → after"] = [f"{fmt.sig(a)} → {fmt.sig(b)}" for a, b in zip(r.start_efficiency, r.final_efficiency, strict=True)]
    return shown
