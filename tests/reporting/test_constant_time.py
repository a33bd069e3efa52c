"""Reports in constant time (issue 23): a figure's cost is bounded by its pixels, not by the run's length."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd

from mission.reporting import timeline as tl
from mission.reporting.timeline import MAX_POINTS, envelope, merge_spans, plot_mission_timeline


def test_envelope_keeps_every_extreme_within_the_point_budget():
    # A year at 60 s, flat at 1 with a single-sample dip to 0 and a single-sample spike to 2.
    t = np.arange(0.0, 365 * 86400.0, 60.0)
    y = np.ones_like(t)
    y[123_457], y[400_001] = 0.0, 2.0
    x, v = envelope(t, y)
    assert len(x) <= MAX_POINTS and len(x) == len(v)
    assert v.min() == 0.0 and v.max() == 2.0  # a one-sample event still shows
    assert np.all(np.diff(x) >= 0)  # still a time series
    assert x[0] == t[0] and x[-1] == t[-1]  # the whole span
    # Where the dip lies: within one bin (~2 * 365 d / MAX_POINTS) of its time.
    assert abs(x[np.argmin(v)] - t[123_457]) <= 2 * t[-1] / MAX_POINTS


def test_envelope_leaves_a_short_series_as_it_is_and_skips_nan():
    t = np.arange(10.0)
    y = np.where(t == 3, np.nan, t)
    x, v = envelope(t, y)
    assert np.array_equal(x, t) and np.array_equal(v, y, equal_nan=True)
    t = np.arange(100_000.0)
    y = np.where(t % 2 == 0, np.nan, 5.0)
    assert np.all(envelope(t, y)[1] == 5.0)


def test_merge_spans_closes_gaps_below_the_resolution_and_clips_to_the_span():
    spans = [(0, 10), (10.5, 20), (50, 60), (95, 200)]
    assert merge_spans(spans, 5, 100, 1.0) == [(5, 20), (50, 60), (95, 100)]
    # A year of 35-min eclipses every 94.5 min merges to at most one rectangle per pixel column.
    year = [(k * 5670.0, k * 5670.0 + 2100.0) for k in range(5563)]
    merged = merge_spans(year, 0.0, 365 * 86400.0, 365 * 86400.0 / MAX_POINTS)
    assert len(merged) <= MAX_POINTS


def test_the_timeline_figure_draws_no_more_than_its_budget_for_a_year(tmp_path, monkeypatch):
    """plot_mission_timeline (what every mission run draws) on a year of samples: every line within MAX_POINTS."""
    n = 365 * 1440  # a year at the default 60 s timeline step
    t = np.arange(n) * 60.0
    frame = pd.DataFrame(
        {
            "controller": "oracle",
            "time_s": t,
            "pair_rate_rel": 0.95 + 0.05 * np.sin(t / 5e3),
            "optimum_dx_um": np.sin(t / 7e4),
            "optimum_dy_um": np.cos(t / 7e4),
            "optimum_dz_um": t / 1e5,
            "structure_C": np.sin(t / 5670.0),
            "bench_C": 10.0,
            "oven_C": 28.4,
            "state_of_charge": 0.9,
        }
    )
    recal = pd.DataFrame({"controller": ["oracle"] * 3000, "start_s": np.linspace(0, t[-1] - 100, 3000), "end_s": np.linspace(0, t[-1] - 100, 3000) + 60.0})
    orbit = SimpleNamespace(eclipses=[(k * 5670.0, k * 5670.0 + 2100.0) for k in range(5563)], passes=[])
    drawn = {}

    def keep(path, fig, tight=True):
        drawn["lines"] = [len(line.get_xdata()) for ax in fig.axes for line in ax.get_lines()]
        drawn["bars"] = [len(c.get_paths()) for ax in fig.axes for c in ax.collections]
        import matplotlib.pyplot as plt

        plt.close(fig)
        return path

    monkeypatch.setattr(tl, "save_figure", keep)
    plot_mission_timeline(frame, recal, orbit, ["oracle"], [], tmp_path / "t.png", (0.0, float(t[-1])), "a year")
    assert drawn["lines"] and max(drawn["lines"]) <= MAX_POINTS
    assert max(drawn["bars"]) <= MAX_POINTS + 1  # eclipses and windows merged below a pixel


def _year(n_controllers: int = 2):
    t = np.arange(365 * 1440) * 60.0
    frames = []
    for k in range(n_controllers):
        rate = np.full(len(t), 0.97)
        rate[200_000 + k] = 0.0  # one sample of a lost alignment
        frames.append(pd.DataFrame({"controller": f"c{k}", "time_s": t, "pair_rate_rel": rate}))
    recal = pd.DataFrame({"controller": ["c0"] * 3000, "start_s": np.linspace(0, t[-1] - 100, 3000), "end_s": np.linspace(0, t[-1] - 100, 3000) + 60.0})
    eclipses = [(k * 5670.0, k * 5670.0 + 2100.0) for k in range(5563)]
    return pd.concat(frames, ignore_index=True), recal, eclipses, float(t[-1])


def test_the_zoomable_view_of_a_year_is_bounded_and_keeps_every_dip(tmp_path):
    import json
    import re

    from mission.reporting.zoom import LEVELS, write_zoom_page

    timeline, recal, eclipses, end = _year()
    page = write_zoom_page(tmp_path / "timeline.html", "a year", timeline, recal, eclipses, ["c0", "c1"], {"c0": "C0", "c1": "C1"}, end)
    assert page.stat().st_size < 2_000_000  # the same size for a year as for a week: bounded by LEVELS
    found = re.search(r"id='data'>(.*?)</script>", page.read_text(), re.S)
    assert found is not None, "the page embeds no data"
    data = json.loads(found.group(1))
    for series in data["series"]:
        assert [len(level["t"]) for level in series["levels"]] == [min(n, 365 * 1440) for n in LEVELS]
        assert all(min(level["v"]) == 0 for level in series["levels"])  # the one-sample loss shows at every zoom
    assert all(len(row["spans"]) <= LEVELS[-1] for row in data["rows"])


def test_the_zoomable_views_script_draws_zooms_and_pans(tmp_path):
    import shutil
    import subprocess
    from pathlib import Path

    from mission.reporting.zoom import write_zoom_page

    node = shutil.which("node")
    if node is None:
        import pytest

        pytest.skip("node is not installed (the page's script is checked with it)")
    timeline, recal, eclipses, end = _year(1)
    page = write_zoom_page(tmp_path / "timeline.html", "a year", timeline, recal, eclipses, ["c0"], {"c0": "C0"}, end)
    check = Path(__file__).with_name("zoom_page_check.js")
    proc = subprocess.run([node, str(check), str(page)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.startswith("ok: lines drawn"), proc.stderr[-2000:]
