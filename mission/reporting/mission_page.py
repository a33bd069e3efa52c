"""The mission run's page: what was flown, the summary, the pass table, recalibrations and figures.

:func:`write_mission_outputs` writes a run's tables after each controller (so an interrupted run
keeps what it finished) and, at the end, the page: :func:`write_mission_page`, which also writes
``passes.csv`` (the pass table in numbers, UTC as ISO 8601).
"""

from __future__ import annotations

import functools
import weakref
from collections.abc import Callable
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

import pandas as pd

from ..parallel import fork_cores, fork_map
from . import fmt
from .files import write_csv
from .groundtrack import plot_ground_track
from .html import Page
from .key import pass_geometry, pass_table_with_key, plot_key
from .mission_report import (
    SUMMARY_COLUMNS,
    SUMMARY_NOTES,
    plot_mission_roc,
    recalibrations_display,
    summary_display,
    write_timeline,
)
from .passes import display_passes, merge_intervals, pairs_in_any_pass, pass_frame, start_datetime
from .timeline import busiest_orbit, plot_mission_timeline
from .zoom import ZOOM_AFTER_S

if TYPE_CHECKING:
    from ..engine.orbitdata import OrbitData
    from ..engine.run import MissionResult
    from ..scenario import Scenario

__all__ = ["write_mission_page", "write_mission_outputs", "mission_frames", "PASS_CAPTION", "recalibration_caption"]

T = TypeVar("T")

#: The most rows a table of the page lists (the CSV files hold them all): the page costs the same for a year.
TABLE_ROWS = 200

PASS_CAPTION = (
    "Every ground pass of the run, in time order. Rise and set are where the elevation crosses the station's "
    "minimum (refined between orbit samples); culmination is the time of highest elevation (refined "
    "between orbit samples as well). Pairs delivered and uptime per pass are approximate: they are integrated from the {step:g} s "
    "timeline samples (each held until the next), so each end of a pass is uncertain by up to one sample; the "
    "summary's totals are integrated on the engine's {engine:g} s step. Passes of neighbouring stations overlap, so "
    "the per-pass figures add up to more than the time in passes; counting each second once, the timeline gives "
    "{sums}."
)


def recalibration_caption(alignment_target: float, more: str = "") -> str:
    """The recalibration table's caption, with the run's own success rule (``schedule.alignment_target``)."""
    return (
        "Each recalibration: when it started, how long its windows lasted in all, what triggered it, whether the "
        f"controller reached {fmt.plain(100 * alignment_target)} % of the predicted maximum count rate "
        f"(schedule.alignment_target) and how long it worked{more}."
    )


def _iso(start: datetime | None, t_s: float) -> str:
    text = fmt.utc(start, t_s)
    return text.replace(" ", "T") + "Z" if text != fmt.MISSING else ""


def orbit_outputs(out: Path, scenario: Scenario, orbit: OrbitData, duration: float) -> dict[str, Callable[[], object]]:
    """The page's outputs that depend on the orbit alone, as jobs: the ground track and the CZML.

    A mission job may run them while the controllers fly and hand their results to
    :func:`write_mission_outputs` (``made``); the page is the same. Each is kept in the disk cache
    (:func:`mission.files.cached_file`, keyed by the orbit's source, the stations, the span and the
    drawing code): the next run of the same orbit writes the same bytes instead of drawing again.
    """
    return {
        "ground_track": lambda: _ground_track(out, scenario, orbit, duration),
        "czml": lambda: _cached_czml(out, scenario, orbit, duration),
        "passes": lambda: _pass_inputs(scenario, orbit, duration),
    }


def _pass_inputs(scenario: Scenario, orbit: OrbitData, duration: float) -> tuple[dict, dict]:
    """The pass frame and the passes' link geometry (SGP4 at every pass sample: ~10 s for a year), as the caches
    of :func:`~.passes.pass_frame` and :func:`~.key.pass_geometry` hold them."""
    from . import key, passes

    pass_geometry(scenario, orbit, pass_frame(scenario, orbit, duration))
    return dict(passes._FRAMES.get(orbit, {})), dict(key._CACHE.get(orbit, {}))


def _seed_pass_inputs(orbit: OrbitData, made: tuple[dict, dict]) -> None:
    """Put what :func:`_pass_inputs` computed (in a worker) into this process's caches."""
    from . import key, passes

    frames, geometry = made
    passes._FRAMES.setdefault(orbit, {}).update(frames)
    key._CACHE.setdefault(orbit, {}).update(geometry)


def _given(value: object) -> object:
    return value


def write_mission_page(
    out: Path,
    scenario: Scenario,
    results: list[MissionResult],
    orbit: OrbitData,
    summary: pd.DataFrame,
    recal: pd.DataFrame,
    timeline: pd.DataFrame,
    made: dict[str, object] | None = None,
) -> list[Path]:
    """Draw the figures, write ``passes.csv`` and ``report.html``; return the figures.

    ``made``: the results of :func:`orbit_outputs`' jobs already run (those are not run again).
    """
    controllers = [r.controller for r in results]
    duration = max((r.duration_s for r in results), default=0.0)
    orbits = max((r.orbits for r in results), default=0.0)
    start = start_datetime(scenario)
    if made and "passes" in made:
        _seed_pass_inputs(orbit, made["passes"])  # type: ignore[arg-type]
    passes = pass_table_with_key(scenario, orbit, timeline, results, duration)
    write_csv(
        out / "passes.csv",
        passes.assign(
            rise_utc=[_iso(start, t) for t in passes.rise_s],
            culmination_utc=[_iso(start, t) for t in passes.culmination_s],
            set_utc=[_iso(start, t) for t in passes.set_s],
        ),
    )
    early = orbit_outputs(out, scenario, orbit, duration)
    del early["passes"]  # (a table, not a file: used above)
    for key, value in (made or {}).items():
        if key in early:
            early[key] = functools.partial(_given, value)  # made while the controllers flew
    jobs: list[Callable[[], object]] = [*_figures(out, scenario, orbit, results, recal, timeline, passes, start, early["ground_track"]), early["czml"]]
    *drawn, czml_written = draw_all(jobs)  # the figures and the CZML at once, on every core
    figs: list[tuple[Path, str]] = drawn  # type: ignore[assignment]
    in_view = sum(b - a for a, b in merge_intervals(list(zip(passes.rise_s, passes.set_s, strict=True))))
    name, period = scenario.name, orbit.period_s
    page = Page(f"Mission report — {name}", scenario.description.strip())
    end = duration
    page.meta(
        [
            ("scenario", name),
            ("controllers", ", ".join(controllers)),
            ("span", f"{fmt.plain(orbits)} orbits = {fmt.duration(duration)} (orbital period {fmt.duration(period)})"),
            ("start (UTC)", f"{fmt.utc(start, 0.0)} (mission time T+00:00:00)"),
            ("end (UTC)", f"{fmt.utc(start, end)} ({fmt.mission_time(end)})"),
            ("seed", str(results[0].seed) if results else fmt.MISSING),
            ("ground stations", ", ".join(f"{s.name} (ε ≥ {s.min_elevation_deg:g}°)" for s in scenario.stations) or "none"),
            ("passes", f"{len(passes)}; some station sees the satellite for {fmt.duration(in_view)} in all"),
        ]
    )
    _tables(page, scenario, summary, recal, timeline, passes, controllers, start, duration)
    page.heading("Figures")
    _zoom(page, out, scenario, recal, timeline, orbit, controllers, duration)
    for path, caption in figs:
        page.figure(path, caption)
    _files(page, bool(czml_written), duration)
    page.write(out / "report.html")
    return [p for p, _ in figs]


def _figures(
    out: Path,
    scenario: Scenario,
    orbit: OrbitData,
    results: list[MissionResult],
    recal: pd.DataFrame,
    timeline: pd.DataFrame,
    passes: pd.DataFrame,
    start: datetime,
    ground_track: Callable[[], object],
) -> list[Callable[[], tuple[Path, str]]]:
    """The page's figures, each a job that draws it and returns its path and caption (:func:`draw_all` runs them):
    the whole run, its busiest orbit, the ground track, the ROC, the key."""
    controllers = [r.controller for r in results]
    duration = max((r.duration_s for r in results), default=0.0)
    orbits = max((r.orbits for r in results), default=0.0)
    stations = [s.name for s in scenario.stations]
    name = scenario.name
    jobs: list[Callable[[], tuple[Path, str]]] = []
    jobs.append(
        lambda: (
            plot_mission_timeline(
                timeline,
                recal,
                orbit,
                controllers,
                stations,
                out / "timeline.png",
                (0.0, duration),
                f"{name}: {fmt.plain(orbits)} orbits, every controller",
                start,
            ),
            f"The whole run ({fmt.duration(duration)}), every controller on the same axes. Top: eclipses, ground "
            "passes (coloured by station) and each controller's recalibration windows. Below: the delivered pair "
            "rate relative to nominal (dotted: the 90 % uptime threshold), how far the coupling optimum has "
            "moved from its nominal place (thermal drift plus vibration), the structure, bench and oven "
            "temperatures, and the battery's state of charge; eclipses shaded grey. Quantities that do not depend "
            "on the controller are drawn once ('all controllers').",
        )
    )
    k = busiest_orbit(recal, orbits)
    period = orbit.period_s
    span = (k * period, min((k + 1) * period, duration))
    jobs.append(
        lambda: (
            plot_mission_timeline(
                timeline, recal, orbit, controllers, stations, out / "timeline_orbit.png", span, f"{name}: orbit {k}, every controller", start
            ),
            f"Zoom on orbit {k} (mission time {fmt.mission_time(span[0])} to {fmt.mission_time(span[1])}, "
            f"from {fmt.utc(start, span[0])} UTC), the orbit with the most recalibrations: the same panels as "
            "the whole-run figure.",
        )
    )
    jobs.append(ground_track)  # type: ignore[arg-type]
    if len(recal):
        jobs.append(
            lambda: (
                plot_mission_roc(recal, out / "roc.png", scenario.benchmark.time_limit_s, title=f"Modified ROC of {name}'s recalibrations"),
                "The modified ROC of the mission's recalibrations: A(t), the share of recalibrations aligned "
                "within t minutes of controller working time, each controller on the same axes with its AUC and "
                "number of recalibrations. The oracle (dashed, if it flew) knows where the optimum is and pays "
                "only for the move and one verification count: a reference for the others, not a controller "
                "that could fly.",
            )
        )
    if len(passes) and any(f"secure_bits_{c}" in passes for c in controllers):
        jobs.append(
            lambda: (
                plot_key(scenario, orbit, passes, controllers, out / "key.png"),
                f"Left: each station's downlink loss (one arm: transmit optics, diffraction and pointing, "
                f"atmosphere, receiver optics and detector) at every {scenario.link.qkd.sample_s:g} s sample of "
                f"its passes, against elevation. Right: the finite-size secure key of each pass as one block "
                f"(BBM92, Tomamichel et al. 2012; {scenario.link.mode} downlink), per controller; passes with no "
                "key (daylight, too short, or booked on the partner station) sit at 0.5 on the log axis. The "
                "key is computed after the run from the pass geometry and each controller's pair rate "
                "(docs/key.md).",
            )
        )
    return jobs


def draw_all(jobs: list[Callable[[], T]]) -> list[T]:
    """Run ``jobs`` (figures: each draws and saves one) and return their results in order.

    With several cores they run in processes forked from this one (:func:`~mission.parallel.fork_map`),
    which inherit the run's frames and matplotlib already imported: a figure is drawn by the same
    code, the files are the same.
    """
    workers = min(len(jobs), fork_cores())
    if workers <= 1:
        return [job() for job in jobs]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401 - imported once here, not in each worker

    out: dict[int, T] = {}
    for i, value in fork_map(lambda job, send: job(), jobs, workers):
        out[i] = value
    return [out[i] for i in range(len(jobs))]


def _tables(
    page: Page,
    scenario: Scenario,
    summary: pd.DataFrame,
    recal: pd.DataFrame,
    timeline: pd.DataFrame,
    passes: pd.DataFrame,
    controllers: list[str],
    start: datetime,
    duration: float,
) -> None:
    """The summary, pass and recalibration sections of the page."""
    page.heading("Summary")
    page.table(
        summary_display(summary),
        "One column per controller; every controller flew the same orbit, temperatures and vibration.",
        table_id="summary",
        formatted=True,
    )
    page.bullets(list(SUMMARY_NOTES))
    page.heading("Passes")
    exact = summary.set_index("controller").pairs_delivered_in_passes
    sums = "; ".join(
        f"{c}: {fmt.count(pairs_in_any_pass(passes, timeline, scenario, c, duration), 'pairs')} (summary: {fmt.count(exact.get(c), 'pairs')})"
        for c in controllers
        if f"pairs_{c}" in passes
    )
    listed = f" The first {TABLE_ROWS} of {len(passes)} passes are listed; all are in passes.csv." if len(passes) > TABLE_ROWS else ""
    page.table(
        display_passes(passes.head(TABLE_ROWS), start, controllers),
        PASS_CAPTION.format(step=scenario.mission.timeline_step_s, engine=scenario.mission.step_s, sums=sums or "no passes") + listed,
        table_id="passes",
        formatted=True,
    )
    page.heading("Recalibrations")
    shown = recalibrations_display(recal, start, TABLE_ROWS)
    more = f" (the first {TABLE_ROWS} of {len(recal)}; all are in recalibrations.csv)" if len(recal) > TABLE_ROWS else ""
    page.table(shown, recalibration_caption(scenario.schedule.alignment_target, more), table_id="recalibrations", formatted=True)


def _zoom(
    page: Page, out: Path, scenario: Scenario, recal: pd.DataFrame, timeline: pd.DataFrame, orbit: OrbitData, controllers: list[str], duration: float
) -> None:
    """A zoomable pair-rate page for a run too long for one figure to show a recalibration."""
    name = scenario.name
    if duration > ZOOM_AFTER_S:  # a pixel of the whole-run figure spans more than a recalibration: zoom in a page
        from .timeline import _colors
        from .zoom import write_zoom_page

        write_zoom_page(
            out / "timeline.html",
            f"{name}: the pair rate over {fmt.duration(duration)}, zoomable",
            timeline,
            recal,
            orbit.eclipses,
            controllers,
            _colors(controllers),
            duration,
        )
        page.raw(
            '<p>A figure of the whole run cannot show one recalibration: <a href="timeline.html">timeline.html</a> '
            "is a zoomable view of the pair rate, eclipses and windows (mouse wheel to zoom, drag to pan).</p>"
        )


def _orbit_only_key(scenario: Scenario, orbit: OrbitData, duration: float, library: str) -> str:
    from importlib import metadata

    try:
        version = metadata.version(library)
    except metadata.PackageNotFoundError:
        version = "-"
    return repr((orbit.source, scenario.name, tuple(scenario.stations), float(duration), library, version))


def _ground_track(out: Path, scenario: Scenario, orbit: OrbitData, duration: float) -> tuple[Path, str]:
    """:func:`~.groundtrack.plot_ground_track` into ``out``, or its bytes and caption from the disk cache."""
    from ..files import cached_file

    path = out / "ground_track.png"
    make = lambda: plot_ground_track(scenario, orbit, duration, path)[1]  # noqa: E731
    if orbit.source is None:
        return path, make()
    code = ("mission.reporting.groundtrack", "mission.reporting.timeline", "mission.reporting.files", "mission.files")
    return path, cached_file("ground_track", _orbit_only_key(scenario, orbit, duration, "matplotlib"), code, path, make)


def _cached_czml(out: Path, scenario: Scenario, orbit: OrbitData, duration: float) -> bool:
    """:func:`_write_czml`, or the same file from the disk cache (looked up first: czml3's import alone is ~0.3 s)."""
    from ..files import cached_file

    if orbit.source is None:
        return _write_czml(out, scenario, orbit, duration)
    key = _orbit_only_key(scenario, orbit, duration, "czml3")
    code = ("mission.reporting.czml", "mission.reporting.passes")
    return cached_file("czml", key, code, out / "orbit.czml", lambda: str(_write_czml(out, scenario, orbit, duration))) == "True"


def _write_czml(out: Path, scenario: Scenario, orbit: OrbitData, duration: float) -> bool:
    """Write ``orbit.czml`` where czml3 is installed; whether it did."""
    from .czml import czml_available, write_czml

    if not czml_available():
        return False
    write_czml(out / "orbit.czml", scenario, orbit, duration)
    return True


def _files(page: Page, czml_written: bool, duration: float) -> None:
    """The files section (and the CZML of the orbit, where it was written)."""
    page.heading("Files")
    page.paragraph(
        "summary.csv, recalibrations.csv, passes.csv, vibrations.csv and timeline.parquet hold every number "
        "shown here; scenario.resolved.yaml and provenance.json say how to repeat the run."
    )
    from .czml import MAX_SPAN_S as CZML_SPAN_S

    if czml_written:
        shown = "" if duration <= CZML_SPAN_S else f" over the first {fmt.duration(CZML_SPAN_S)} of the run"
        page.paragraph(
            f"orbit.czml: the orbit, eclipses, stations and passes on the run's UTC clock{shown}, for Cesium (drop it on https://sandcastle.cesium.com)."
        )


def mission_frames(results: list[MissionResult]) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    summary = pd.DataFrame([r.summary for r in results])
    first = [c for c in SUMMARY_COLUMNS if c in summary]
    summary = summary[first + [c for c in summary.columns if c not in first]]
    recal = pd.DataFrame([row for r in results for row in r.recalibrations])
    if recal.empty:
        recal = pd.DataFrame(columns=["controller", "orbit", "start_s", "end_s", "trigger", "aligned", "time_to_align_s", "energy_Wh"])
    frames = [_timeline_frame(r) for r in results]
    timeline = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    return summary, recal, timeline


#: id(result) -> (a weak reference to it, its samples, the frame): each result's timeline becomes a
#: DataFrame once, not again after each later controller and for the figures (a year is ~500 000 rows).
_TIMELINES: dict[int, tuple[weakref.ref, int, pd.DataFrame]] = {}
#: out -> what its tables were last written from (weak references to the results, their lengths).
_WRITTEN: dict[Path, list[tuple[weakref.ref, int, int]]] = {}


def _timeline_frame(result: MissionResult) -> pd.DataFrame:
    """``result.timeline`` (a list of sample dicts) as a DataFrame with a ``controller`` column first, cached."""
    hit = _TIMELINES.get(id(result))
    if hit is not None and hit[0]() is result and hit[1] == len(result.timeline):
        return hit[2]
    rows = result.timeline
    keys = list(rows[0]) if rows else []
    if rows and all(len(r) == len(keys) for r in rows):  # the usual case: every sample has the same fields
        frame = pd.DataFrame({"controller": [result.controller] * len(rows), **{k: [r[k] for r in rows] for k in keys}})
    else:
        frame = pd.DataFrame([{"controller": result.controller, **row} for row in rows])
    for key in [k for k, (ref, _, _) in _TIMELINES.items() if ref() is None]:
        del _TIMELINES[key]
    _TIMELINES[id(result)] = (weakref.ref(result), len(rows), frame)
    return frame


def write_mission_outputs(
    out: Path, scenario: Scenario, results: list[MissionResult], orbit: OrbitData, figures_too: bool, made: dict[str, object] | None = None
) -> list[Path]:
    """Write a mission run's tables (and, at the end, its figures, ``passes.csv`` and ``report.html``) into ``out``.

    Called after each controller finishes with ``figures_too=False`` (so an interrupted run keeps
    what it finished) and once at the end with ``figures_too=True``.
    """
    summary, recal, timeline = mission_frames(results)
    last = _WRITTEN.get(Path(out))
    same = (
        last is not None
        and len(last) == len(results)
        and all(ref() is r and n == len(r.timeline) and m == len(r.recalibrations) for (ref, n, m), r in zip(last, results, strict=True))
    )
    if not same or not (Path(out) / "timeline.parquet").is_file():
        # (the end-of-run call gets the results the last per-controller call wrote: the tables are on disk)
        write_csv(out / "summary.csv", summary)
        write_csv(out / "recalibrations.csv", recal)
        write_timeline(out / "timeline.parquet", timeline)
        vib = pd.DataFrame([{"controller": r.controller, **v} for r in results for v in r.vibrations])
        write_csv(out / "vibrations.csv", vib)
        _WRITTEN[Path(out)] = [(weakref.ref(r), len(r.timeline), len(r.recalibrations)) for r in results]
    if not figures_too:
        return []
    return write_mission_page(out, scenario, results, orbit, summary, recal, timeline, made)
