"""``timeline.html``: a zoomable view of a long mission's pair rate, in one self-contained file (no network).

A figure of a month or a year cannot show one recalibration (a pixel column spans hours), so a
run longer than :data:`ZOOM_AFTER_S` also writes this page, linked from ``report.html``: the
delivered pair rate of each controller, the eclipses and each controller's recalibration
windows on one time axis; the mouse wheel zooms about the pointer, dragging pans, a double
click shows the whole run again.

It costs the same for a week or a year: each controller's series is kept as a pyramid of
min-max envelopes (:func:`mission.reporting.timeline.envelope`) of :data:`LEVELS` points, the
finest no longer than the timeline itself, and the page draws the coarsest level that still has
about two points per pixel of what is in view. The full samples stay in ``timeline.parquet``.
"""

from __future__ import annotations

import html
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from .files import write_text
from .timeline import envelope, merge_spans

__all__ = ["ZOOM_AFTER_S", "LEVELS", "write_zoom_page"]

#: Runs longer than this get a zoomable view [s]: a week, where the whole-run figure's pixel is ~8 min.
ZOOM_AFTER_S = 7 * 86400.0
#: Points of each level of the pyramid, coarse to fine (a level is skipped when the series is shorter).
LEVELS = (2_400, 9_600, 38_400)

_SCRIPT = r"""
const D = JSON.parse(document.getElementById('data').textContent);
const cv = document.getElementById('view'), ctx = cv.getContext('2d');
const W = () => cv.clientWidth, H = 360, L = 60, R = 10, T = 10, B = 40;
let v0 = D.t0, v1 = D.t1, drag = null;
function resize() { cv.width = W() * devicePixelRatio; cv.height = (H + 20 * D.rows.length) * devicePixelRatio;
  cv.style.height = (H + 20 * D.rows.length) + 'px'; ctx.setTransform(devicePixelRatio, 0, 0, devicePixelRatio, 0, 0); draw(); }
const X = t => L + (t - v0) / (v1 - v0) * (W() - L - R), Y = v => T + (1 - v / 1.05) * (H - T - B);
function unit(span) { return span > 3 * 86400 ? [86400, 'd'] : span > 3 * 3600 ? [3600, 'h'] : [60, 'min']; }
function draw() {
  const w = W(); ctx.clearRect(0, 0, w, cv.height); ctx.font = '12px sans-serif';
  ctx.fillStyle = 'rgba(60,60,90,0.12)';
  for (const [a, b] of D.rows[0].spans) if (b >= v0 && a <= v1) ctx.fillRect(X(a), T, Math.max(X(b) - X(a), 1), H - T - B);
  ctx.strokeStyle = '#999'; ctx.setLineDash([3, 3]); ctx.beginPath(); ctx.moveTo(L, Y(0.9)); ctx.lineTo(w - R, Y(0.9));
  ctx.stroke(); ctx.setLineDash([]);
  D.series.forEach(s => {
    const need = 2 * (w - L - R) * (D.t1 - D.t0) / (v1 - v0);
    const lv = s.levels.find(l => l.t.length >= need) || s.levels[s.levels.length - 1];
    ctx.strokeStyle = s.color; ctx.lineWidth = 1.2; ctx.beginPath(); let on = false;
    for (let i = 0; i < lv.t.length; i++) {
      const t = lv.t[i]; if (t < v0 && (i + 1 >= lv.t.length || lv.t[i + 1] < v0)) continue; if (t > v1 && on) { ctx.lineTo(X(t), Y(lv.v[i] / 1000)); break; }
      const x = X(t), y = Y(lv.v[i] / 1000); on ? ctx.lineTo(x, y) : ctx.moveTo(x, y); on = true; }
    ctx.stroke(); });
  D.rows.forEach((r, k) => { const y = H + 4 + 20 * k; ctx.fillStyle = r.color;
    for (const [a, b] of r.spans) if (b >= v0 && a <= v1) ctx.fillRect(X(a), y, Math.max(X(b) - X(a), 1.5), 12);
    ctx.fillStyle = '#222'; ctx.fillText(r.label, 2, y + 10); });
  ctx.strokeStyle = '#333'; ctx.strokeRect(L, T, w - L - R, H - T - B); ctx.fillStyle = '#222';
  for (const v of [0, 0.2, 0.4, 0.6, 0.8, 1.0]) ctx.fillText(v.toFixed(1), L - 28, Y(v) + 4);
  const [u, name] = unit(v1 - v0), step = niceStep((v1 - v0) / u / 8) * u;
  for (let t = Math.ceil(v0 / step) * step; t <= v1; t += step) { const x = X(t);
    ctx.fillText((t / u).toFixed(step / u < 1 ? 1 : 0), x - 10, H - B + 16); }
  ctx.fillText('mission time [' + name + ']  (wheel: zoom, drag: pan, double click: whole run)', L, H - 6);
}
function niceStep(x) { const p = Math.pow(10, Math.floor(Math.log10(x))), m = x / p; return (m < 2 ? 1 : m < 5 ? 2 : 5) * p; }
cv.addEventListener('wheel', e => { e.preventDefault(); const f = e.deltaY > 0 ? 1.25 : 0.8;
  const t = v0 + (e.offsetX - L) / (W() - L - R) * (v1 - v0); let a = t - (t - v0) * f, b = t + (v1 - t) * f;
  if (b - a < 600) return; v0 = Math.max(D.t0, a); v1 = Math.min(D.t1, b); draw(); }, {passive: false});
cv.addEventListener('mousedown', e => drag = [e.offsetX, v0, v1]);
window.addEventListener('mouseup', () => drag = null);
cv.addEventListener('mousemove', e => { if (!drag) return; const d = (e.offsetX - drag[0]) / (W() - L - R) * (drag[2] - drag[1]);
  let a = drag[1] - d, b = drag[2] - d; if (a < D.t0) { b += D.t0 - a; a = D.t0; } if (b > D.t1) { a -= b - D.t1; b = D.t1; }
  v0 = a; v1 = b; draw(); });
cv.addEventListener('dblclick', () => { v0 = D.t0; v1 = D.t1; draw(); });
window.addEventListener('resize', resize); resize();
"""


def _levels(t: np.ndarray, y: np.ndarray) -> list[dict]:
    out = []
    for n in LEVELS:
        x, v = envelope(t, y, n)
        out.append({"t": np.round(x).astype(int).tolist(), "v": np.round(np.nan_to_num(v, nan=0.0) * 1000).astype(int).tolist()})
        if len(x) == len(t):  # the series itself: no finer level
            break
    return out


def write_zoom_page(
    out: Path,
    title: str,
    timeline: pd.DataFrame,
    recal: pd.DataFrame,
    eclipses: Sequence,
    controllers: Sequence[str],
    colors: dict[str, str],
    duration_s: float,
) -> Path:
    """Write ``out`` (``timeline.html``): each controller's pair rate, the eclipses and the windows, zoomable."""
    finest = (duration_s or 1.0) / LEVELS[-1]
    series: list[dict] = []
    rows: list[dict] = [{"label": "eclipse", "color": "#445", "spans": [[round(a), round(b)] for a, b in merge_spans(eclipses, 0.0, duration_s, finest)]}]
    for name in controllers:
        f = timeline[timeline.controller == name]
        if f.empty:
            continue
        series.append({"name": name, "color": colors[name], "levels": _levels(f.time_s.to_numpy(float), f.pair_rate_rel.to_numpy(float))})
        rc = recal[recal.controller == name] if len(recal) else recal
        spans = list(zip(rc.start_s, rc.end_s, strict=True)) if len(rc) else []
        rows.append({"label": f"recal. {name}", "color": colors[name], "spans": [[round(a), round(b)] for a, b in merge_spans(spans, 0.0, duration_s, finest)]})
    data = {"t0": 0, "t1": round(duration_s), "series": series, "rows": rows}
    legend = " ".join(f'<span style="color:{s["color"]}">━ {html.escape(s["name"])}</span>' for s in series)
    body = (
        f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        "<style>body{font-family:sans-serif;margin:1.5em;max-width:1400px}canvas{width:100%;display:block;"
        "cursor:grab;border:1px solid #ddd}</style></head><body>"
        f"<h1>{html.escape(title)}</h1><p>The delivered pair rate relative to nominal (dashed: the 90 % uptime "
        "threshold), eclipses shaded, each controller's recalibration windows below. Drawn from min-max envelopes "
        "(every dip shows); the samples themselves are in timeline.parquet. " + legend + "</p>"
        "<canvas id='view'></canvas>"
        f"<script type='application/json' id='data'>{json.dumps(data, separators=(',', ':'))}</script>"
        f"<script>{_SCRIPT}</script></body></html>"
    )
    return write_text(out, body)
