"""The pass table: every ground pass with its station, rise/culmination/set in UTC and what it delivered.

The passes (rise, set and culmination, each refined between samples) come from the orbit
(:class:`mission.engine.orbitdata.OrbitData`): the culmination is the maximum of the
elevation interpolated from cubics through the station-to-satellite vector
(:class:`mission.orbit.track.Pass` ``culmination_s``), found when the pass was; the report
propagates nothing.

Pairs delivered and uptime per pass are integrated from the run's timeline, which is
sampled every ``mission.timeline_step_s`` (60 s by default): each sample holds for the
interval that follows it. The mission summary's totals are integrated on the engine's own
step (``mission.step_s``) and are exact; the per-pass figures are approximate to about one
timeline sample at each end of a pass, and the report's caption says so.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from datetime import datetime
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..metrics import UPTIME_THRESHOLD
from . import fmt

if TYPE_CHECKING:
    from ..engine.orbitdata import OrbitData
    from ..scenario import Scenario

__all__ = ["start_datetime", "culmination_times_s", "pass_frame", "pass_metrics", "pass_table", "pairs_in_any_pass", "merge_intervals", "display_passes"]


def start_datetime(scenario: Scenario) -> datetime:
    """The UTC instant of mission time 0 (``orbit.start_utc``, else the element epoch)."""
    from ..orbit.ephemeris import start_time

    return start_time(scenario.orbit).utc_datetime()


def culmination_times_s(passes) -> np.ndarray:
    """The time of highest elevation of each pass [s from the start] (the orbit's, see the module notes)."""
    return np.array([p.culmination_s for p in passes], dtype=float)


#: orbit -> {(stations, duration_s): its pass frame} (the culminations cost one SGP4 search per pass: once per orbit)
_FRAMES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def pass_frame(scenario: Scenario, orbit: OrbitData, duration_s: float | None = None) -> pd.DataFrame:
    """One row per pass (within ``duration_s``): station, rise/culmination/set [s], max elevation, eclipse.

    Kept per orbit (a copy is returned: callers add columns), so the run's report and its key figure, or a
    worker that made it while the controllers flew (:func:`mission.reporting.mission_page.orbit_outputs`),
    search the culminations once.
    """
    key = (repr(scenario.stations), duration_s)
    store = _FRAMES.setdefault(orbit, {})
    if key not in store:
        store[key] = _pass_frame(scenario, orbit, duration_s)
    return store[key].copy()


def _pass_frame(scenario: Scenario, orbit: OrbitData, duration_s: float | None) -> pd.DataFrame:
    ps = [p for p in orbit.passes if duration_s is None or p.start_s < duration_s]
    names = [s.name for s in scenario.stations]
    culm = culmination_times_s(ps)
    return pd.DataFrame(
        {
            "station": [names[p.station_index] if p.station_index < len(names) else str(p.station_index) for p in ps],
            "rise_s": [p.start_s for p in ps],
            "culmination_s": culm,
            "set_s": [p.end_s for p in ps],
            "max_elevation_deg": [p.max_elevation_deg for p in ps],
            "duration_s": [p.end_s - p.start_s for p in ps],
            "in_eclipse": [p.in_eclipse for p in ps],
        }
    )


def _hold_weights(t: np.ndarray, end: float, a: float, b: float) -> np.ndarray:
    """Seconds of ``[a, b]`` covered by each sample, each holding until the next (the last until ``end``)."""
    right = np.append(t[1:], max(end, t[-1]))
    return np.clip(np.minimum(right, b) - np.maximum(t, a), 0.0, None)


def pass_metrics(passes: pd.DataFrame, timeline: pd.DataFrame, scenario: Scenario, controllers: Sequence[str], duration_s: float) -> pd.DataFrame:
    """Per pass and controller: pairs delivered into the fibre and the share of the pass at >= 90 % of nominal.

    The pair rate at a sample is ``photon_rate(brightness) * coupling_efficiency`` (the
    engine's own expression, :meth:`mission.engine.satellite.Satellite._account`).
    """
    from ..source.model import SourceModel

    model = SourceModel.from_config(scenario.source, scenario.bench)
    rows = []
    for name in controllers:
        tl = timeline[timeline.controller == name].sort_values("time_s")
        if tl.empty:
            continue
        t = tl.time_s.to_numpy(float)
        rate = np.asarray(model.photon_rate_for_brightness(tl.brightness_rel.to_numpy(float)), float) * tl.coupling_efficiency.to_numpy(float)
        ok = tl.pair_rate_rel.to_numpy(float) >= UPTIME_THRESHOLD
        for i, rise, set_ in zip(passes.index, passes.rise_s.to_numpy(float), passes.set_s.to_numpy(float), strict=True):
            end = min(set_, duration_s)
            # Only the samples that hold during [rise, end] weigh (the others' weights are 0): a pass costs
            # its own length, not the whole timeline's (a year has ~2 000 passes and ~500 000 samples).
            lo = max(int(np.searchsorted(t, rise, side="right")) - 1, 0)
            hi = max(int(np.searchsorted(t, end, side="left")), lo + 1)
            w = _hold_weights(t[lo:hi], duration_s if hi >= len(t) else float(t[hi]), rise, end)
            covered = float(w.sum())
            rows.append(
                {
                    "pass": i,
                    "controller": name,
                    "pairs": float(np.dot(w, rate[lo:hi])),
                    "uptime": float(np.dot(w, ok[lo:hi])) / covered if covered > 0 else float("nan"),
                }
            )
    return pd.DataFrame(rows, columns=["pass", "controller", "pairs", "uptime"])


def merge_intervals(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Merge overlapping intervals."""
    out: list[tuple[float, float]] = []
    for a, b in sorted(intervals):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def pairs_in_any_pass(passes: pd.DataFrame, timeline: pd.DataFrame, scenario: Scenario, controller: str, duration_s: float) -> float:
    """Pairs delivered while at least one station sees the satellite, from the timeline.

    Passes of neighbouring stations overlap (their visibility circles do), so the sum over
    passes counts the shared seconds twice; this counts each second once, as the mission
    summary's ``pairs_delivered_in_passes`` does, and is the figure to compare with it.
    """
    union = merge_intervals([(float(a), float(min(b, duration_s))) for a, b in zip(passes.rise_s, passes.set_s, strict=True)])
    spans = pd.DataFrame({"rise_s": [a for a, _ in union], "set_s": [b for _, b in union]})
    m = pass_metrics(spans, timeline, scenario, [controller], duration_s)
    return float(m.pairs.sum())


def pass_table(scenario: Scenario, orbit: OrbitData, timeline: pd.DataFrame, controllers: Sequence[str], duration_s: float) -> pd.DataFrame:
    """The pass list with, per controller, ``pairs_<name>`` and ``uptime_<name>`` columns (numbers, not text);
    :func:`mission.reporting.key.pass_table_with_key` adds the link and key columns."""
    passes = pass_frame(scenario, orbit, duration_s)
    metrics = pass_metrics(passes, timeline, scenario, controllers, duration_s)
    for name in controllers:
        m = metrics[metrics.controller == name].set_index("pass")
        passes[f"pairs_{name}"] = m.pairs.reindex(passes.index)
        passes[f"uptime_{name}"] = m.uptime.reindex(passes.index)
    return passes


def display_passes(table: pd.DataFrame, start: datetime | None, controllers: Sequence[str]) -> pd.DataFrame:
    """The pass table as the report shows it: UTC beside mission time, units, one pair of columns per controller."""
    out = pd.DataFrame(
        {
            "station": table.station,
            "rise (UTC)": [fmt.utc(start, t) for t in table.rise_s],
            "mission time": [fmt.mission_time(t) for t in table.rise_s],
            "culmination (UTC)": [fmt.utc(start, t)[11:] for t in table.culmination_s],
            "set (UTC)": [fmt.utc(start, t)[11:] for t in table.set_s],
            "max elevation": [fmt.quantity(v, "°") for v in table.max_elevation_deg],
            "duration": fmt.durations(table.duration_s.tolist()),
            "satellite in": ["eclipse" if v else "sunlight" for v in table.in_eclipse],
        }
    )
    if "arm_loss_culmination_dB" in table:
        out["link loss at culmination"] = [fmt.quantity(v, "dB", 3) for v in table.arm_loss_culmination_dB]
    for name in controllers:
        if f"pairs_{name}" in table:
            out[f"pairs delivered, {name}"] = [fmt.count(v) for v in table[f"pairs_{name}"]]
            out[f"uptime, {name}"] = [fmt.percent(v) for v in table[f"uptime_{name}"]]
        if f"secure_bits_{name}" in table:
            out[f"QBER, {name}"] = [fmt.percent(v) for v in table[f"qber_{name}"]]
            out[f"secure key, {name}"] = [fmt.count(v, "bits") for v in table[f"secure_bits_{name}"]]
    return out
