"""What the report pages say, read from their HTML (the browser test checks how they lay out)."""

import re
from html.parser import HTMLParser

import pandas as pd
import pytest


class _Page(HTMLParser):
    """Tables by id (rows of cell texts), figure captions, image alts, all visible text."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self.captions: list[str] = []
        self.text: list[str] = []
        self.all_text = ""
        self._table: list[list[str]] | None = None
        self._row: list[str] | None = None
        self._cell: list[str] | None = None
        self._in_caption = self._in_style = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self._in_style = tag == "style"
        if tag == "table":
            self._table = self.tables.setdefault(a.get("id", f"t{len(self.tables)}"), [])
        elif tag == "tr" and self._table is not None:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []
        elif tag == "figcaption":
            self._in_caption = True
            self.captions.append("")

    def handle_endtag(self, tag):
        self._in_style = False
        if tag == "table":
            self._table = None
        elif tag == "tr" and self._row is not None and self._table is not None:
            self._table.append(self._row)
            self._row = None
        elif tag in ("td", "th") and self._cell is not None and self._row is not None:
            self._row.append("".join(self._cell))
            self._cell = None
        elif tag == "figcaption":
            self._in_caption = False

    def handle_data(self, data):
        if self._in_style:
            return
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)
        if self._in_caption:
            self.captions[-1] += data


def _read(path):
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    page.all_text = " ".join(page.text)
    return page


@pytest.mark.parametrize("kind", ["run", "sweep", "benchmark", "source"])
def test_pages_show_no_exponent_notation_and_caption_every_figure(report_folders, kind):
    page = _read(report_folders[kind] / "report.html")
    assert not re.search(r"\d[eE][+-]?\d", page.all_text), re.findall(r"\S*\d[eE][+-]?\d\S*", page.all_text)[:5]
    assert page.captions, "a report without figures"
    for caption in page.captions:
        words = re.sub(r"\(\S+\.png\)\s*$", "", caption).strip()  # the file's name follows the caption
        assert len(words) > 40 and ".png" not in words, caption


def test_mission_page_has_the_pass_table_with_utc_and_station(report_folders):
    folder = report_folders["run"]
    page = _read(folder / "report.html")
    header, *rows = page.tables["passes"]
    assert header[:8] == ["station", "rise (UTC)", "mission time", "culmination (UTC)", "set (UTC)", "max elevation", "duration", "satellite in"]
    assert {"pairs delivered, ha", "uptime, oracle"} <= set(header)
    passes = pd.read_csv(folder / "passes.csv")
    assert len(rows) == len(passes) >= 1
    # The smoke orbit starts 2017-05-22T00:00:00Z (the Micius default); its first pass is over Xinglong near T+3 h.
    assert rows[0][0] == "Xinglong" and rows[0][1].startswith("2017-05-22 03:")
    assert rows[0][2].startswith("T+03:")
    # Pairs while any station sees the satellite, from the 60 s timeline, against the engine's own total (30 s
    # steps, in or out of a pass by the state at each step's start): they differ by at most one engine step at
    # each end of each stretch of pass time.
    from mission.reporting.passes import pairs_in_any_pass
    from mission.scenario import load_scenario

    from .conftest import SMOKE

    scenario = load_scenario(SMOKE)
    timeline = pd.read_parquet(folder / "timeline.parquet")
    summary = pd.read_csv(folder / "summary.csv").set_index("controller")
    tolerance = 2 * scenario.mission.step_s * len(passes) / passes.duration_s.sum()
    for name in ("ha", "oracle"):
        assert pairs_in_any_pass(passes, timeline, scenario, name, 1e12) == pytest.approx(summary.pairs_delivered_in_passes[name], rel=tolerance)


def test_mission_summary_is_one_column_per_controller_with_units(report_folders):
    header, *rows = _read(report_folders["run"] / "report.html").tables["summary"]
    assert header == ["quantity", "ha", "oracle"]
    cells = {r[0]: r[1:] for r in rows}
    assert all(v.endswith("%") for v in cells["uptime (pair rate ≥ 90 % of nominal)"])
    assert all(v.endswith("pairs") for v in cells["pairs delivered in passes"])
    # A time with its unit, or "—" when a controller had no recalibration, or "not reached".
    assert all(re.search(r"(s|min|h|—|not reached)$", v) for v in cells["median time to align"])


def test_oracle_is_labelled_as_a_reference_not_a_floor(report_folders):
    text = (report_folders["benchmark"] / "report.html").read_text(encoding="utf-8")
    assert "knows where the optimum is" in text
    for kind in ("run", "benchmark"):
        assert "floor" not in (report_folders[kind] / "report.html").read_text(encoding="utf-8")


def test_roc_legend_names_the_oracle_and_gives_the_closed_form_auc():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from mission.reporting.roc import ORACLE_LABEL, draw_roc

    fig, ax = plt.subplots()
    # AUC = mean(1 - min(t, T)/T), unaligned (NaN) counting 0 (paper, Eq. 1; DESIGN.md): (0.9 + 0.5 + 0) / 3.
    draw_roc(ax, np.array([360.0, 1800.0, np.nan]), 3600.0, "oracle")
    draw_roc(ax, np.array([3600.0]), 3600.0, "ha")
    labels = [line.get_label() for line in ax.get_lines()]
    plt.close(fig)
    assert labels == [f"{ORACLE_LABEL}: AUC 0.467, n = 3", "ha: AUC 0.000, n = 1"]


def test_benchmark_and_source_pages_have_their_tables(report_folders):
    bench = _read(report_folders["benchmark"] / "report.html")
    header, *rows = bench.tables["auc"]
    assert header[:3] == ["controller", "trials", "modified AUC"] and [r[0] for r in rows] == ["oracle", "ha"]
    source = _read(report_folders["source"] / "report.html")
    quantities = [r[0] for r in source.tables["headline"][1:]]
    assert quantities[:2] == ["degeneracy temperature", "peak brightness at"]
