"""Two mission runs side by side (``mission compare RUN_A RUN_B``): what differs, and what it changed.

:func:`compare_runs` reads two folders written by ``mission run``, lists the scenario fields
and run options that differ, tabulates each controller's headline figures for A and B with
the difference B − A, overlays both runs' modified ROC curves and headline metrics, and writes
``comparison.csv`` and ``report.html`` into the output folder.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from . import fmt
from .files import save_figure, write_csv
from .html import Page
from .roc import controller_label, draw_roc
from .runfolder import COMPARED_FILE, RunFolder, read_mission_run

__all__ = ["COMPARED", "compare_runs", "comparison_table", "scenario_differences", "format_delta"]

#: The summary columns compared, in the order shown.
COMPARED = (
    "recalibrations",
    "aligned_fraction",
    "alignment_auc",
    "median_time_to_align_s",
    "uptime",
    "pass_uptime",
    "pairs_delivered_in_passes",
    "alignment_energy_Wh",
    "heater_energy_Wh",
    "min_state_of_charge",
)
_FRACTIONS = {"aligned_fraction", "uptime", "pass_uptime", "min_state_of_charge"}


def _flatten(data: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(data, dict):
        out: dict[str, Any] = {}
        for k, v in data.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: data}


def scenario_differences(a: RunFolder, b: RunFolder) -> pd.DataFrame:
    """Every scenario field (dotted path) and run option whose value differs between A and B."""
    fa, fb = _flatten(a.scenario_data), _flatten(b.scenario_data)
    for run, flat in ((a, fa), (b, fb)):
        flat["(run) seed"] = run.provenance.get("seed")
        flat["(run) orbits"] = run.provenance.get("orbits")
        flat["(run) controllers"] = ", ".join(run.controllers)
    keys = [k for k in dict.fromkeys([*fa, *fb]) if fa.get(k) != fb.get(k)]
    return pd.DataFrame({"field": keys, "A": [_text(fa.get(k, "(absent)")) for k in keys], "B": [_text(fb.get(k, "(absent)")) for k in keys]})


def _text(v: Any) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_text(x) for x in v) + "]"
    return "—" if v is None else str(v)


def format_delta(column: str, d: float) -> str:
    """A difference B − A in the column's unit; fractions in percentage points."""
    if d is None or not np.isfinite(d):
        return fmt.MISSING if d is None or np.isnan(d) else ("+∞" if d > 0 else "−∞")
    sign = "+" if d > 0 else ""
    if column in _FRACTIONS:
        return f"{sign}{fmt.sig(100 * d)}{fmt.NBSP}pp"
    if column == "alignment_auc":
        return f"{sign}{d:.3f}".replace("-", "−")
    return sign + fmt.format_value(column, d)


def comparison_table(sa: pd.DataFrame, sb: pd.DataFrame, columns: Sequence[str] = COMPARED) -> pd.DataFrame:
    """Numbers: one row per controller present in either run and compared column, with A, B and B − A."""
    rows = []
    names = list(dict.fromkeys([*sa.controller.astype(str), *sb.controller.astype(str)]))
    ia, ib = sa.set_index(sa.controller.astype(str)), sb.set_index(sb.controller.astype(str))
    for name in names:
        for c in columns:
            va = float(ia.at[name, c]) if name in ia.index and c in ia else float("nan")
            vb = float(ib.at[name, c]) if name in ib.index and c in ib else float("nan")
            rows.append({"controller": name, "quantity": c, "A": va, "B": vb, "B_minus_A": vb - va})
    return pd.DataFrame(rows, columns=["controller", "quantity", "A", "B", "B_minus_A"])


def _display(table: pd.DataFrame) -> pd.DataFrame:
    # A and B of a row in the same unit (106 s and 371 s, not 106 s and 6.18 min).
    pairs = [fmt.format_column(c, [a, b]) for c, a, b in zip(table.quantity, table.A, table.B, strict=True)]
    return pd.DataFrame(
        {
            "controller": table.controller,
            "quantity": [fmt.label(c) for c in table.quantity],
            "A": [p[0] for p in pairs],
            "B": [p[1] for p in pairs],
            "B − A": [format_delta(c, v) for c, v in zip(table.quantity, table.B_minus_A, strict=True)],
        }
    )


def _plots(out: Path, a: RunFolder, b: RunFolder, ra: pd.DataFrame, rb: pd.DataFrame, table: pd.DataFrame, horizon_s: float) -> list[tuple[Path, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(table.controller))
    colors = {n: ("k" if n == "oracle" else f"C{i}") for i, n in enumerate(names)}
    figs = []
    if len(ra) or len(rb):
        fig, ax = plt.subplots(figsize=(8, 5.2))
        for tag, rec, ls in (("A", ra, "-"), ("B", rb, "--")):
            for name, g in rec.groupby("controller", sort=False):
                draw_roc(
                    ax,
                    g.time_to_align_s.to_numpy(float),
                    horizon_s,
                    str(name),
                    color=colors.get(str(name), "C9"),
                    ls=ls,
                    label=f"{tag}: {controller_label(str(name))}, AUC {fmt.auc(_auc(g.time_to_align_s, horizon_s))}, n = {len(g)}",
                )
        ax.set(
            xlim=(0, horizon_s / 60),
            ylim=(0, 1.02),
            xlabel="alignment time t [min]",
            ylabel="A(t): share of recalibrations aligned within t",
            title="Modified ROC, A (solid) and B (dashed)",
        )
        ax.grid(alpha=0.3)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=8.5, frameon=False)
        fig.tight_layout()
        figs.append(
            (
                save_figure(out / "roc.png", fig),
                "The modified ROC of both runs' recalibrations on the same axes: A solid, B dashed, one colour per "
                "controller, each with its AUC and number of recalibrations.",
            )
        )
    metrics = ["uptime", "pass_uptime", "alignment_auc", "alignment_energy_Wh"]
    fig, axes = plt.subplots(1, len(metrics), figsize=(12, 3.8))
    x = np.arange(len(names))
    for ax, m in zip(axes, metrics, strict=True):
        sub = table[table.quantity == m].set_index("controller").reindex(names)
        ax.bar(x - 0.2, sub.A, 0.4, color=[colors[n] for n in names], alpha=0.55, label="A")
        ax.bar(x + 0.2, sub.B, 0.4, color=[colors[n] for n in names], hatch="//", edgecolor="w", label="B")
        ax.set_xticks(x, names)
        ax.set_title(fmt.label(m) if not m.endswith("_Wh") else f"{fmt.label(m)} [Wh]", fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=2, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    figs.append((save_figure(out / "metrics.png", fig), "Headline metrics per controller, A (left bar, light) beside B (right bar, hatched)."))
    return figs


def _auc(times, horizon_s: float) -> float:
    from ..metrics import modified_auc

    return modified_auc(np.asarray(times, float), horizon_s)


def _recal(folder: Path) -> pd.DataFrame:
    try:
        return pd.read_csv(folder / "recalibrations.csv")
    except (pd.errors.EmptyDataError, FileNotFoundError):
        return pd.DataFrame(columns=["controller", "time_to_align_s"])


def write_compared(out: Path, a: RunFolder, b: RunFolder) -> Path:
    """``compared.json``: which two runs this folder compares (how ``mission runs`` lists a comparison)."""
    import json
    from datetime import datetime, timezone

    from .files import write_text

    return write_text(
        out / COMPARED_FILE,
        json.dumps(
            {
                "a": str(a.path),
                "b": str(b.path),
                "scenarios": [a.scenario, b.scenario],
                "controllers": list(dict.fromkeys([*a.controllers, *b.controllers])),
                "started_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            },
            indent=2,
        )
        + "\n",
    )


def compare_runs(run_a: Path, run_b: Path, out: Path) -> Path:
    """Compare two mission run folders into ``out``; return the path of ``out/report.html``.

    Raises:
        MissionError: when a folder does not exist or was not written by ``mission run``.
    """
    a, b = read_mission_run(Path(run_a)), read_mission_run(Path(run_b))
    out = Path(out)
    sa, sb = pd.read_csv(a.path / "summary.csv"), pd.read_csv(b.path / "summary.csv")
    ra, rb = _recal(a.path), _recal(b.path)
    table = comparison_table(sa, sb)
    write_csv(out / "comparison.csv", table)
    write_compared(out, a, b)
    diffs = scenario_differences(a, b)
    horizon = float(_flatten(a.scenario_data).get("benchmark.time_limit_s") or 3600.0)
    figs = _plots(out, a, b, ra, rb, table, horizon)
    page = Page(
        f"Comparison — {a.scenario} ({a.path.name}) vs {b.scenario} ({b.path.name})",
        "Two mission runs side by side: A is the first folder, B the second; differences are B − A.",
    )
    page.meta(
        [
            ("A", f"{a.path} — scenario {a.scenario}, {', '.join(a.controllers)}, started {a.stamp or '—'}"),
            ("B", f"{b.path} — scenario {b.scenario}, {', '.join(b.controllers)}, started {b.stamp or '—'}"),
        ]
    )
    page.heading("What differs")
    page.table(
        diffs,
        "Scenario fields (dotted paths of the resolved scenarios) and run options that differ; every other field is the same."
        if len(diffs)
        else "None: the two runs have the same resolved scenario, seed, orbits and controllers.",
        table_id="differences",
        formatted=True,
    )
    page.heading("Headline figures")
    page.table(_display(table), "Each controller's figures in A and B; fractions differ in percentage points (pp).", table_id="comparison", formatted=True)
    page.heading("Figures")
    for path, caption in figs:
        page.figure(path, caption)
    return page.write(out / "report.html")
