"""An index of the output folders under ``reports/`` (``mission runs``): one row per run, newest first.

:func:`index_runs` finds every folder a command wrote (:mod:`.runfolder` tells the kind) and
reads its headline figures: per controller, a mission run's uptime, uptime during passes and
modified AUC; a sweep's pooled uptime and AUC; a benchmark's AUC; a source's degeneracy and
peak-brightness temperatures (from its ``headline.json``, as its report gives them); a
comparison's two folders. Each row also shows the ``--set`` changes its command made. :func:`write_runs_index` writes the table as an HTML page with
a link to each folder's ``report.html``.
"""

from __future__ import annotations

import html
import os
from pathlib import Path

import pandas as pd

from . import fmt
from .files import write_text
from .html import CSS
from .outdir import run_state
from .runfolder import RunFolder, read_folder, set_overrides

__all__ = ["INDEX_COLUMNS", "index_runs", "headline", "write_runs_index", "write_index_html"]

INDEX_COLUMNS = ["path", "kind", "scenario", "controllers", "stamp", "seed", "overrides", "span", "headline", "report"]


def _csv(path: Path) -> pd.DataFrame:
    try:
        return pd.read_csv(path)
    except (FileNotFoundError, pd.errors.EmptyDataError, pd.errors.ParserError):
        return pd.DataFrame()


def _json(path: Path) -> dict:
    import json

    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _per_controller(frame: pd.DataFrame, parts: list[tuple[str, str]]) -> str:
    out = []
    for _, r in frame.iterrows():
        bits = [f"{name} {fmt.format_value(col, r[col])}" for col, name in parts if col in frame]
        out.append(f"{r.controller}: " + ", ".join(bits))
    return "; ".join(out)


def headline(info: RunFolder) -> tuple[str, str]:
    """``(span, headline)`` of a folder: how much it covers and its key figures, as text."""
    f = info.path
    if info.kind == "run":
        s = _csv(f / "summary.csv")
        span = f"{fmt.plain(s.orbits.max())} orbits" if "orbits" in s and len(s) else ""
        return span, _per_controller(s, [("uptime", "uptime"), ("pass_uptime", "in passes"), ("alignment_auc", "AUC")])
    if info.kind == "sweep":
        c = _csv(f / "comparison.csv")
        span = f"{len(c)} variant × controller rows" if len(c) else "no finished tasks"
        if len(c) and "variant" in c:
            c = c[c.variant == c.variant.iloc[0]]
        return span, _per_controller(c, [("uptime", "uptime"), ("alignment_auc", "AUC")])
    if info.kind == "benchmark":
        a = _csv(f / "auc.csv")
        span = f"{int(a.trials.max())} trials" if "trials" in a and len(a) else ""
        return span, _per_controller(a, [("auc", "AUC"), ("median_time_to_align_s", "median")])
    if info.kind == "compare":
        a, b = info.provenance.get("a", ""), info.provenance.get("b", "")
        return "", f"A {a} vs B {b}"
    numbers = _json(f / "headline.json")
    if "degeneracy_temperature_C" in numbers and "peak_brightness_temperature_C" in numbers:  # as the report says
        return "0–100 °C", (
            f"collinear from {fmt.quantity(numbers['degeneracy_temperature_C'], '°C', 4)}; brightest at "
            f"{fmt.quantity(numbers['peak_brightness_temperature_C'], '°C', 4)}"
        )
    t = _csv(f / "source_vs_temperature.csv")  # a folder from before headline.json: the table's grid
    if "signal_nm" not in t or t.empty:
        return "", ""
    collinear = t[t.signal_nm.notna()]
    t_deg = fmt.quantity(collinear.temperature_C.min(), "°C", 4) if len(collinear) else fmt.MISSING
    peak = fmt.quantity(t.loc[t.brightness_rel.idxmax(), "temperature_C"], "°C", 4)
    return "0–100 °C", f"collinear from {t_deg}; brightest at {peak} (on the table's grid)"


def index_runs(root: Path) -> pd.DataFrame:
    """One row per output folder under ``root`` (``root`` itself included), newest first.

    Columns: ``path`` (relative to root), ``kind`` (run/sweep/benchmark/source/compare), ``scenario``,
    ``controllers`` (comma-separated), ``stamp`` (ISO 8601 UTC), ``seed``, ``overrides`` (the
    command's ``--set PATH=VALUE`` changes, space-separated), ``span``,
    ``headline`` (key figures per controller, as text) and ``report`` (the report page, relative
    to root, or "" when the folder has none). An empty or missing root gives an empty table.
    """
    root = Path(root)
    rows = []
    if root.is_dir():
        for here, dirs, _files in os.walk(root):
            dirs[:] = sorted(d for d in dirs if d not in ("parts", "__pycache__") and not d.startswith("."))
            info = read_folder(Path(here))
            if info is None:
                continue
            dirs[:] = []  # a run folder's subfolders are its own (parts/, checkpoints)
            span, head = headline(info)
            state = run_state(Path(here))
            if state in ("unfinished", "running"):  # a killed run's folder is not a result (issue 24)
                head = f"[{state.upper()}: {'killed or failed' if state == 'unfinished' else 'being written'}] {head}"
            rel = Path(here).relative_to(root).as_posix()
            report = Path(here) / "report.html"
            rows.append(
                {
                    "path": rel,
                    "kind": info.kind,
                    "scenario": info.scenario,
                    "controllers": ",".join(info.controllers),
                    "stamp": info.stamp,
                    "seed": info.seed,
                    "overrides": " ".join(set_overrides(str(info.provenance.get("command", "")))),
                    "span": span,
                    "headline": head,
                    "report": report.relative_to(root).as_posix() if report.is_file() else "",
                }
            )
    frame = pd.DataFrame(rows, columns=INDEX_COLUMNS)
    return frame.sort_values(["stamp", "path"], ascending=[False, True], kind="stable").reset_index(drop=True)


def write_runs_index(frame: pd.DataFrame, out: Path, title: str = "Runs") -> Path:
    """The index as a self-contained HTML page at ``out``; report links are relative to ``out``'s folder.

    ``frame`` is :func:`index_runs`'s table for some root; links resolve when ``out`` sits in
    that root (the usual ``reports/index.html``).
    """
    out = Path(out)
    head = ["folder", "kind", "scenario", "controllers", "when (UTC)", "seed", "--set", "span", "headline figures"]
    rows = []
    for r in frame.itertuples(index=False):
        folder = html.escape(r.path or ".")
        link = f'<a href="{html.escape(r.report)}">{folder}</a>' if r.report else folder
        when = html.escape(str(r.stamp).replace("T", " ").replace("Z", ""))
        seed = "" if pd.isna(r.seed) else str(int(r.seed))
        cells = [
            link,
            html.escape(r.kind),
            html.escape(r.scenario),
            html.escape(r.controllers.replace(",", ", ")),
            when,
            seed,
            html.escape(r.overrides),
            html.escape(r.span),
            html.escape(r.headline),
        ]
        rows.append("<tr>" + "".join(f'<td class="text">{c}</td>' for c in cells) + "</tr>")
    if not rows:
        rows.append(f'<tr><td class="text" colspan="{len(head)}">(no run folders found)</td></tr>')
    body = (
        f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{CSS}</style></head><body><h1>{html.escape(title)}</h1>"
        f"<p>{len(frame)} output folder(s), newest first. Each folder links to its report.</p>"
        '<div class="box"><table id="runs"><thead><tr>'
        + "".join(f"<th>{h}</th>" for h in head)
        + "</tr></thead><tbody>"
        + "".join(rows)
        + "</tbody></table></div></body></html>"
    )
    return write_text(out, body)


def write_index_html(root: Path, table: pd.DataFrame | None = None) -> Path:
    """Write ``root/index.html``: the index of the run folders under ``root`` (``table``, else :func:`index_runs`)."""
    root = Path(root)
    frame = index_runs(root) if table is None else table
    return write_runs_index(frame, root / "index.html", title=f"Runs under {root}")
