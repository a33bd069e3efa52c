"""The report pages in a real browser: Debian's Chromium driven by Playwright, at a 1280-px viewport.

Opens the mission run, sweep, benchmark and source reports (small runs on
``scenarios/smoke.yaml``, :mod:`.conftest`) and checks what a reader on a laptop would hit:
console errors, anything wider than the viewport (a table may scroll, but only inside its own
box), images that did not load, and, on the mission report, the pass table.

Needs the ``chromium`` Debian package and ``playwright`` from PyPI (the ``browser`` extra);
it never downloads a browser (no ``playwright install``): it drives the system Chromium
(``$MISSION_CHROMIUM``, else ``chromium`` on the PATH) and skips, saying which, when either is
missing. Screenshots go to the test's temporary folder, and also to ``$MISSION_SCREENSHOTS``
when set; the README's are made with::

    MISSION_SCREENSHOTS=docs/screenshots python -m pytest tests/reporting/test_browser.py
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (pip install playwright, or the project's 'browser' extra)")

VIEWPORT = {"width": 1280, "height": 860}
KINDS = ("run", "sweep", "benchmark", "source")

# Everything measured in the page at once: widths, boxes, images, the pass table.
MEASURE = """() => {
  const vw = window.innerWidth, wide = [], overflow = [];
  for (const el of document.querySelectorAll('body *')) {
    const r = el.getBoundingClientRect();
    const name = el.tagName.toLowerCase() + (el.id ? '#' + el.id : '') + (el.className ? '.' + el.className : '');
    if (r.width > vw + 0.5) wide.push(name + ' ' + Math.round(r.width) + ' px');
    if (!el.closest('.box') || el.classList.contains('box'))
      if (r.right > vw + 0.5) overflow.push(name + ' right ' + Math.round(r.right) + ' px');
  }
  const images = [...document.images];
  return {
    viewport: vw, scrollWidth: document.documentElement.scrollWidth, wide: wide.slice(0, 8),
    overflow: overflow.slice(0, 8), images: images.length,
    broken: images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.alt.slice(0, 60)),
    passRows: document.querySelectorAll('table#passes tbody tr').length,
  };
}"""


def _chromium() -> str:
    path = os.environ.get("MISSION_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    if not path:
        pytest.skip("no system Chromium (apt-get install chromium, or set MISSION_CHROMIUM to its path)")
    return path


@pytest.fixture(scope="module")
def browser():
    executable = _chromium()
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, args=["--no-sandbox"])
        yield b
        b.close()


def _save_small_png(src: Path, dest_dir: str | None) -> None:
    """Copy a screenshot to ``dest_dir``, reduced to a 256-colour palette (a few tens of kB)."""
    if not dest_dir:
        return
    from PIL import Image

    dest = Path(dest_dir)
    dest.mkdir(parents=True, exist_ok=True)
    with Image.open(src) as im:
        im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(dest / src.name, optimize=True)


@pytest.mark.parametrize("kind", KINDS)
def test_report_in_chromium(browser, report_folders, tmp_path, kind):
    page = browser.new_page(viewport=VIEWPORT)
    errors: list[str] = []
    page.on("console", lambda msg: errors.append(msg.text) if msg.type == "error" else None)
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.on("requestfailed", lambda req: errors.append(f"failed request {req.url[:80]}"))
    page.goto((report_folders[kind] / "report.html").resolve().as_uri(), wait_until="load")
    m = page.evaluate(MEASURE)
    shot = tmp_path / f"{kind}_report.png"
    page.screenshot(path=str(shot))
    _save_small_png(shot, os.environ.get("MISSION_SCREENSHOTS"))
    if kind == "run":
        for name, locator in (
            ("passes", page.locator("#passes").locator("xpath=..")),
            ("timeline", page.locator("figure").first),
            ("ground_track", page.locator("figure").nth(2)),
        ):
            part = tmp_path / f"run_report_{name}.png"
            locator.screenshot(path=str(part))
            _save_small_png(part, os.environ.get("MISSION_SCREENSHOTS"))
    page.close()
    assert errors == []
    assert m["scrollWidth"] <= m["viewport"] == VIEWPORT["width"]
    assert m["wide"] == [], "elements wider than the viewport"
    assert m["overflow"] == [], "elements past the right edge, outside a scrolling table box"
    assert m["images"] >= 1 and m["broken"] == []
    if kind == "run":
        assert m["passRows"] >= 1, "the mission report has no pass table rows"
