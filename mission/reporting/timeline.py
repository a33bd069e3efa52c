"""The mission timeline, every controller on the same axes: events, pair rate, offsets, temperatures, charge.

One figure per span (the whole run, and a zoom on one orbit). The top panel is an event
chart (eclipses, passes, each controller's recalibration windows), so the shading needs no
legend over the data; the other panels overlay one line per controller where the quantity
depends on the controller, and one line marked "all controllers" where it does not (the
orbit and disturbances are shared; only alignment heat and power differ). Legends sit to
the right of the axes. A UTC axis runs along the top beside mission time.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import datetime
from pathlib import Path

import numpy as np
import pandas as pd

from ..metrics import UPTIME_THRESHOLD
from .files import save_figure
from .roc import controller_label

__all__ = ["plot_mission_timeline", "busiest_orbit", "station_color", "envelope", "merge_spans", "MAX_POINTS"]

#: The most points a line of the figure gets: about two per pixel column of its axes (11 in at 120 dpi
#: is ~1,300 px), so that drawing costs the same for a day or a year (the full data is in timeline.parquet).
MAX_POINTS = 2400


def station_color(index: int) -> str:
    """A station's colour in every figure (C4 on: C0-C3 are the controllers')."""
    return f"C{(index + 4) % 10}"


def _colors(controllers: Sequence[str]) -> dict[str, str]:
    out, k = {}, 0
    for name in controllers:
        if name == "oracle":
            out[name] = "k"
        else:
            out[name] = f"C{k % 10}"
            k += 1
    return out


def envelope(t: np.ndarray, y: np.ndarray, max_points: int = MAX_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` cut to at most ``max_points``: the minimum and maximum of each of ``max_points // 2`` bins.

    A line through each bin's extremes covers the same pixels as the full series at the figure's
    resolution (the min-max decimation of plotting libraries), so a dip to zero that lasts one
    sample still shows. Bins hold equal numbers of samples (the timeline is evenly sampled);
    the minimum is drawn at the bin's first time and the maximum at its last, or the reverse when
    the maximum comes first. NaN samples are skipped unless a bin holds only NaN.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    n = len(t)
    if n <= max_points:
        return t, y
    bins = max(1, max_points // 2)
    starts = np.unique(np.linspace(0, n, bins + 1).astype(int)[:-1])
    ends = np.append(starts[1:], n) - 1
    with np.errstate(invalid="ignore"):
        lo = np.fmin.reduceat(y, starts)
        hi = np.fmax.reduceat(y, starts)
    # Which extreme comes first in each bin: compare the first index of each (ties: the minimum first).
    index = np.arange(n)
    big = n + 1
    first_lo = np.minimum.reduceat(np.where(y == np.repeat(lo, np.diff(np.append(starts, n))), index, big), starts)
    first_hi = np.minimum.reduceat(np.where(y == np.repeat(hi, np.diff(np.append(starts, n))), index, big), starts)
    hi_first = first_hi < first_lo
    a = np.where(hi_first, hi, lo)
    b = np.where(hi_first, lo, hi)
    return np.column_stack([t[starts], t[ends]]).ravel(), np.column_stack([a, b]).ravel()


def merge_spans(spans, t0: float, t1: float, resolution_s: float) -> list[tuple[float, float]]:
    """The parts of ``spans`` inside ``[t0, t1]``, sorted, with gaps shorter than ``resolution_s`` closed.

    A figure of a year cannot show a gap of a minute: merging what no pixel separates keeps
    the number of rectangles (and the drawing time) bounded by the figure's width, not the run's length.
    """
    out: list[list[float]] = []
    for a, b in sorted((max(float(a), t0), min(float(b), t1)) for a, b in spans if b >= t0 and a <= t1):
        if out and a - out[-1][1] < resolution_s:
            out[-1][1] = max(out[-1][1], b)
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]


def busiest_orbit(recal: pd.DataFrame, orbits: float) -> int:
    """The orbit with the most recalibrations (all controllers), or 0."""
    if recal.empty or "orbit" not in recal:
        return 0
    k = int(recal.orbit.value_counts().idxmax())
    return min(k, max(0, int(np.ceil(orbits)) - 1))


def _same(frames: list[pd.DataFrame], column: str, tol: float) -> bool:
    ref = frames[0][column].to_numpy(float)
    return all(len(f) == len(ref) and np.nanmax(np.abs(f[column].to_numpy(float) - ref), initial=0.0) <= tol for f in frames[1:])


def _utc_axis(ax, start: datetime | None) -> None:
    if start is None:
        return
    import matplotlib.dates as mdates

    base = mdates.date2num(start.replace(tzinfo=None))
    sec = ax.secondary_xaxis("top", functions=(lambda h: base + h / 24.0, lambda d: (d - base) * 24.0))
    loc = mdates.AutoDateLocator(minticks=3, maxticks=8)
    sec.xaxis.set_major_locator(loc)
    sec.xaxis.set_major_formatter(mdates.ConciseDateFormatter(loc))
    sec.set_xlabel("UTC", fontsize=9)
    sec.tick_params(labelsize=8)


def plot_mission_timeline(
    timeline: pd.DataFrame,
    recal: pd.DataFrame,
    orbit,
    controllers: Sequence[str],
    stations: Sequence[str],
    out: Path,
    span_s: tuple[float, float],
    title: str,
    start: datetime | None = None,
) -> Path:
    """Draw the timeline of ``span_s`` with all ``controllers`` overlaid (see the module notes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t0, t1 = span_s
    pixel_s = max(t1 - t0, 1.0) / MAX_POINTS  # what one pixel column of the axes spans, about
    colors = _colors(controllers)
    per = {n: timeline[(timeline.controller == n) & (timeline.time_s >= t0) & (timeline.time_s <= t1)] for n in controllers}
    per = {n: f for n, f in per.items() if len(f)}
    names = list(per)
    frames = list(per.values())
    fig, axes = plt.subplots(
        6, 1, figsize=(11, 13), sharex=True, gridspec_kw={"height_ratios": [0.4 + 0.2 * (len(names) + len(stations) + 1), 2, 1.4, 1.4, 1.4, 1.2]}
    )
    ev = axes[0]

    def bars(spans, min_width_s: float = 0.0):
        """``broken_barh`` spans in hours: merged below a pixel, each at least ``min_width_s`` wide (to show)."""
        return [(a / 3600, max(b - a, min_width_s) / 3600) for a, b in merge_spans(spans, t0, t1, pixel_s)]

    eclipses = _event_rows(ev, orbit, recal, names, stations, colors, bars, title, start)

    def plot(ax, f, y, **kw):
        x, v = envelope(f.time_s.to_numpy(float) / 3600, np.asarray(y, float))
        ax.plot(x, v, **kw)

    def lines(ax, column, ylabel, transform=None, shared_tol=None, **kw):
        if shared_tol is not None and len(frames) > 1 and _same(frames, column, shared_tol):
            f = frames[0]
            y = f[column] if transform is None else transform(f)
            plot(ax, f, y, color="C7", label="all controllers", **kw)
        else:
            for n, f in per.items():
                y = f[column] if transform is None else transform(f)
                plot(ax, f, y, color=colors[n], label=controller_label(n) if n != "oracle" else "oracle", **kw)
        ax.set_ylabel(ylabel)

    ax = axes[1]
    lines(ax, "pair_rate_rel", "pair rate / nominal", lw=1.1)
    ax.axhline(UPTIME_THRESHOLD, color="grey", ls=":", lw=1, label=f"{UPTIME_THRESHOLD:.0%} (uptime threshold)")
    ax.set_ylim(0, 1.05)
    ax = axes[2]
    lines(ax, "optimum_dx_um", "lateral offset of\nthe optimum [µm]", transform=lambda f: np.hypot(f.optimum_dx_um, f.optimum_dy_um), shared_tol=0.05, lw=1.0)
    ax = axes[3]
    lines(ax, "optimum_dz_um", "axial offset of\nthe optimum [µm]", shared_tol=0.05, lw=1.0)
    ax = axes[4]
    if frames:
        _temperatures(ax, frames[0], plot)
    ax.set_ylabel("temperature [°C]")
    ax = axes[5]
    lines(ax, "state_of_charge", "state of charge", shared_tol=1e-4, lw=1.1)
    ax.set_xlabel("mission time [h]")
    _finish_panels(fig, axes, eclipses, t0, t1)
    return save_figure(out, fig, tight=False)


def _finish_panels(fig, axes, eclipses: list[tuple[float, float]], t0: float, t1: float) -> None:
    """Every panel below the events: eclipses shaded, a grid, its legend at the right; the span and the margins."""
    from matplotlib.collections import PolyCollection

    # Eclipses shaded over the whole height, one collection a panel (not one artist per eclipse).
    verts = [[(a, 0.0), (a, 1.0), (a + w, 1.0), (a + w, 0.0)] for a, w in eclipses]
    for i, ax in enumerate(axes[1:], start=1):
        if verts:
            ax.add_collection(PolyCollection(verts, facecolor="#445", alpha=0.10, lw=0, transform=ax.get_xaxis_transform()), autolim=False)
        ax.grid(alpha=0.25)
        if i != 4 and ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axes[-1].set_xlim(t0 / 3600, t1 / 3600)
    # Fixed margins (the legends take the right fifth): laid out without measuring every text, drawn once.
    fig.subplots_adjust(left=0.085, right=0.765, bottom=0.045, top=0.935, hspace=0.12)


def _event_rows(
    ev, orbit, recal: pd.DataFrame, names: Sequence[str], stations: Sequence[str], colors: dict, bars, title: str, start: datetime | None
) -> list[tuple[float, float]]:
    """The top panel: one row each for eclipses, each station's passes, each controller's windows; the eclipse bars."""
    # One row each: eclipses, each station's passes, each controller's recalibration windows.
    rows = ["eclipse"] + [f"pass {s}" for s in stations] + [f"recal. {n}" for n in names]
    eclipses = bars(orbit.eclipses)
    ev.broken_barh(eclipses, (0.6, 0.8), color="#445")
    for k in range(len(stations)):
        mine = [(p.start_s, p.end_s) for p in orbit.passes if p.station_index == k]
        ev.broken_barh(bars(mine, 3.6), (1.6 + k, 0.8), color=station_color(k))
    first = 2 + len(stations)
    for i, n in enumerate(names):
        rc = recal[recal.controller == n] if len(recal) else recal
        spans = list(zip(rc.start_s, rc.end_s, strict=True)) if len(rc) else []
        ev.broken_barh(bars(spans, 3.6), (first + i - 0.3, 0.6), color=colors[n])
    ev.set_yticks(range(1, len(rows) + 1), rows, fontsize=8)
    ev.set_ylim(0.4, len(rows) + 0.6)
    ev.invert_yaxis()
    ev.set_title(title)
    _utc_axis(ev, start)

    return eclipses


def _temperatures(ax, f: pd.DataFrame, plot) -> None:
    """The temperature panel: structure and bench on the left axis, the oven on the right."""
    plot(ax, f, f.structure_C, color="C8", label="structure")
    plot(ax, f, f.bench_C, color="C9", label="optical bench")
    oven = ax.twinx()
    plot(oven, f, f.oven_C, color="C3", lw=1.0, label="crystal oven (right axis)")
    oven.ticklabel_format(axis="y", useOffset=False)
    oven.set_ylabel("oven [°C]", color="C3")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = oven.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="upper left", bbox_to_anchor=(1.08, 1.0), fontsize=8, frameon=False)
