"""Self-contained HTML report pages: formatted tables in their own boxes, embedded figures with captions.

A page is readable without the code and without a network: the figures are embedded as
``data:`` PNGs, the style sheet is inline, there is no script. Layout rules that the
browser test (``tests/reporting/test_browser.py``) checks in Chromium at a 1280-px viewport:
nothing is wider than the page; a table wraps its headers and, if it still does not fit,
scrolls inside its own box; every figure has a caption that says what it shows.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from .files import write_text
from .fmt import format_table

__all__ = ["CSS", "Page", "table_html", "figure_html", "slug"]

CSS = """
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;max-width:1180px;margin:1.5em auto;padding:0 16px;
     color:#1d2329;line-height:1.45;font-size:15px}
h1{font-size:1.6em;margin:.2em 0 .4em}h2{font-size:1.25em;margin:1.6em 0 .4em;border-bottom:1px solid #dde2e6}
h3{font-size:1.05em;margin:1.2em 0 .3em}
p,li{max-width:95ch}
.meta{color:#4b5560;font-size:.92em}
.meta dt{font-weight:600;float:left;clear:left;width:11em}.meta dd{margin:0 0 .15em 11.5em}
.box{width:fit-content;max-width:100%;overflow-x:auto;margin:.6em 0 1.2em;border:1px solid #e3e7ea;border-radius:4px}
table{border-collapse:collapse;font-size:13px;font-variant-numeric:tabular-nums;width:auto;max-width:100%}
.cap{text-align:left;color:#4b5560;font-size:12.5px;padding:6px 8px;margin:0;max-width:110ch}
th,td{border-bottom:1px solid #e8ebee;padding:4px 6px;vertical-align:top}
th{background:#f4f6f8;text-align:left;font-weight:600;max-width:14em;overflow-wrap:break-word}
td{text-align:right}td.text{text-align:left}
tbody tr:nth-child(even){background:#fafbfc}
table.wide{font-size:11.5px}table.wide th,table.wide td{padding:3px 4px}table.wide th{hyphens:auto}
figure{margin:1.4em 0}img{max-width:100%;height:auto;display:block;border:1px solid #eef0f2}
figcaption{color:#4b5560;font-size:13px;margin-top:.4em;max-width:95ch}.file{color:#7a848d;font-size:12px}
code{background:#f4f6f8;padding:0 3px;border-radius:3px;overflow-wrap:anywhere}
nav{font-size:.92em}nav a{margin-right:1em}
"""


def slug(text: str) -> str:
    """An HTML id from a heading: ``"Pass table" -> "pass-table"``."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"


def table_html(frame: pd.DataFrame, caption: str = "", table_id: str | None = None, formatted: bool = False, index: bool = False) -> str:
    """A table in its own scrolling box; cells formatted by :func:`~.fmt.format_table` unless ``formatted``.

    Text columns (names, stations, times) are left-aligned, numbers right-aligned.
    """
    shown = frame.reset_index() if index else frame
    cells = shown if formatted else format_table(shown)
    text_cols = [i for i, c in enumerate(shown.columns) if not pd.api.types.is_numeric_dtype(shown[c]) or pd.api.types.is_bool_dtype(shown[c])]
    ident = f' id="{html.escape(table_id)}"' if table_id else ""
    out = ['<div class="box">']
    if caption:  # above the table, as wide as the box (a <caption> is only as wide as its table)
        out.append(f'<p class="cap">{html.escape(caption)}</p>')
    wide = ' class="wide"' if len(cells.columns) > 12 else ""  # many columns: smaller type, so they fit
    out.append(f"<table{ident}{wide}>")
    out.append("<thead><tr>" + "".join(f"<th>{html.escape(str(c))}</th>" for c in cells.columns) + "</tr></thead><tbody>")
    for row in cells.itertuples(index=False):
        out.append(
            "<tr>"
            + "".join(f'<td class="text">{html.escape(str(v))}</td>' if i in text_cols else f"<td>{html.escape(str(v))}</td>" for i, v in enumerate(row))
            + "</tr>"
        )
    if len(cells) == 0:
        out.append(f'<tr><td class="text" colspan="{max(1, len(cells.columns))}">(none)</td></tr>')
    out.append("</tbody></table></div>")
    return "".join(out)


def figure_html(path: Path, caption: str, alt: str = "") -> str:
    """A PNG embedded as a data URI, with its caption."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return (
        f'<figure><img alt="{html.escape(alt or caption)}" src="data:image/png;base64,{data}">'
        f'<figcaption>{html.escape(caption)} <span class="file">({html.escape(Path(path).name)})</span>'
        "</figcaption></figure>"
    )


@dataclass
class Page:
    """An HTML report page built section by section, then written atomically.

    Example:
        >>> page = Page("mission report — smoke", "Two orbits of the smoke scenario.")
        >>> page.heading("Summary"); page.table(frame, "One column per controller.")
    """

    title: str
    intro: str = ""
    parts: list[str] = field(default_factory=list)
    headings: list[tuple[str, str]] = field(default_factory=list)

    def heading(self, text: str, level: int = 2) -> None:
        ident = "sec-" + slug(text)  # never the id of a table in the section
        if level == 2:
            self.headings.append((ident, text))
        self.parts.append(f'<h{level} id="{ident}">{html.escape(text)}</h{level}>')

    def paragraph(self, text: str) -> None:
        self.parts.append(f"<p>{html.escape(text)}</p>")

    def meta(self, items: Iterable[tuple[str, str]]) -> None:
        """A definition list of facts about the run (what, when, how)."""
        self.parts.append('<dl class="meta">' + "".join(f"<dt>{html.escape(k)}</dt><dd>{html.escape(v)}</dd>" for k, v in items) + "</dl>")

    def bullets(self, items: Sequence[str]) -> None:
        self.parts.append("<ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in items) + "</ul>")

    def table(self, frame: pd.DataFrame, caption: str = "", table_id: str | None = None, formatted: bool = False, index: bool = False) -> None:
        self.parts.append(table_html(frame, caption, table_id, formatted, index))

    def figure(self, path: Path, caption: str) -> None:
        self.parts.append(figure_html(path, caption))

    def raw(self, fragment: str) -> None:
        self.parts.append(fragment)

    def render(self) -> str:
        nav = ""
        if len(self.headings) > 2:
            nav = "<nav>" + "".join(f'<a href="#{i}">{html.escape(t)}</a>' for i, t in self.headings) + "</nav>"
        return "\n".join(
            [
                "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
                "<meta name='viewport' content='width=device-width, initial-scale=1'>",
                f"<title>{html.escape(self.title)}</title><style>{CSS}</style></head><body>",
                f"<h1>{html.escape(self.title)}</h1>",
                f"<p>{html.escape(self.intro)}</p>" if self.intro else "",
                nav,
                *self.parts,
                "</body></html>",
            ]
        )

    def write(self, path: Path) -> Path:
        return write_text(path, self.render())
