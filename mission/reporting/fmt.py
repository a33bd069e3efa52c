"""Numbers as a reader wants them: units, sensible precision, no ``1.5e+04``.

Every report cell goes through :func:`format_value` (by column name) or one of the
formatters here. The rules:

* three significant figures by default, positional notation between 10⁻³ and 10⁴;
* outside that, ``4.78 × 10⁸`` with a superscript exponent (never ``e+08``);
* times pick their unit (``12.3 s``, ``4.6 min``, ``2.5 h``, ``3.1 d``), one unit per table
  column (:func:`durations`, :func:`energies`: ``106 s`` and ``371 s``, not ``106 s`` and
  ``6.18 min``); fractions show as percentages; counts of things stay integers with thin-space
  thousands;
* UTC and mission time of the same instant agree to the second (both round to the nearest);
* a value and its unit are joined by a no-break space, so a cell wraps between quantities,
  never inside one.

Columns are recognised by the project's naming convention (units in names: ``_s``, ``_Wh``,
``_C``, ``_deg``, ``_um``, ...) plus a few named ones (:data:`COLUMNS`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from datetime import datetime, timedelta, timezone

import numpy as np
import pandas as pd

__all__ = [
    "NBSP",
    "sig",
    "plain",
    "celsius",
    "quantity",
    "duration",
    "count",
    "percent",
    "auc",
    "utc",
    "mission_time",
    "label",
    "format_value",
    "format_table",
    "format_column",
    "text_table",
    "durations",
    "energies",
    "COLUMNS",
]

NBSP = "\u00a0"
_SUPER = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
MISSING = "—"


def _bad(x) -> bool:
    return x is None or (isinstance(x, float) and math.isnan(x)) or (isinstance(x, (np.floating,)) and np.isnan(x))


def sig(x: float, digits: int = 3) -> str:
    """``x`` to ``digits`` significant figures: positional for 10⁻³ ≤ |x| < 10⁴, else ``m × 10ⁿ``."""
    if _bad(x):
        return MISSING
    x = float(x)
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    if x == 0:
        return "0"
    mag = math.floor(math.log10(abs(x)))
    if -3 <= mag < 4:
        decimals = max(0, digits - 1 - mag)
        text = f"{round(x, decimals):.{decimals}f}"
        return text.replace("-", "−")
    mant_text, exp_text = f"{x:.{digits - 1}e}".split("e")  # Python rounds (9.996e5 -> 1.00e+06) and handles subnormals
    return f"{mant_text}{NBSP}×{NBSP}10{str(int(exp_text)).translate(_SUPER)}".replace("-", "−", 1)


def quantity(x: float, unit: str, digits: int = 3) -> str:
    """``x`` with its unit, e.g. ``quantity(2.286, "Wh") == "2.29 Wh"``."""
    text = sig(x, digits)
    if text == MISSING or not unit:
        return text
    return f"{text}{unit}" if unit == "°" else f"{text}{NBSP}{unit}"


_TIME_UNITS = ((120.0, 1.0, "s"), (7200.0, 60.0, "min"), (172800.0, 3600.0, "h"), (math.inf, 86400.0, "d"))


def _time_unit(a: float) -> tuple[float, str]:
    return next((scale, unit) for limit, scale, unit in _TIME_UNITS if a < limit)


def duration(seconds: float, digits: int = 3, never: str = "not reached", unit: str | None = None) -> str:
    """A time span in the unit that reads best: s below 2 min, min below 2 h, h below 2 d, then d (or ``unit``)."""
    if _bad(seconds):
        return MISSING
    s = float(seconds)
    if math.isinf(s):
        return never
    if unit is not None:
        scale = next(sc for _, sc, u in _TIME_UNITS if u == unit)
        return quantity(s / scale, unit, digits)
    scale, name = _time_unit(abs(s))
    return quantity(s / scale, name, digits)


def _magnitudes(values) -> np.ndarray:
    """The finite, non-zero magnitudes among ``values`` (what a column's unit is chosen for)."""
    a = np.abs(np.asarray([float(v) for v in values if not _bad(v)], float))
    return a[np.isfinite(a) & (a > 0)]


def durations(values, digits: int = 3, never: str = "not reached") -> list[str]:
    """A column of time spans in one unit: the one that reads best for its shortest (``1.27 s``, ``272 s``, ``1540 s``).

    The shortest sets the unit so that no cell reads ``0.0212 min``; the longest then has more digits.
    """
    a = _magnitudes(values)
    unit = _time_unit(float(a.min()))[1] if a.size else None
    return [duration(v, digits, never, unit) for v in values]


def energy(value: float, unit: str | None = None) -> str:
    """An energy in Wh: in mWh below 0.1 Wh (or in ``unit``, ``"Wh"`` or ``"mWh"``)."""
    if _bad(value):
        return quantity(value, "Wh")
    v = float(value)
    if unit is None:
        unit = "mWh" if 0 < abs(v) < 0.1 else "Wh"
    return quantity(v * 1e3, "mWh") if unit == "mWh" else quantity(v, "Wh")


def energies(values) -> list[str]:
    """A column of energies [Wh] in one unit: mWh when every one is below 0.1 Wh, else Wh."""
    a = _magnitudes(values)
    unit = None if not a.size else ("mWh" if a.max() < 0.1 else "Wh")
    return [energy(v, unit) for v in values]


def count(x: float, unit: str = "", digits: int = 3) -> str:
    """A count: exact below 10⁴ (``1 234``), ``4.78 × 10⁸`` above."""
    if _bad(x):
        return MISSING
    v = float(x)
    if math.isinf(v):
        return "∞"
    text = f"{round(v):,}".replace(",", "\u2009") if abs(v) < 1e4 else sig(v, digits)
    return f"{text}{NBSP}{unit}" if unit else text


def percent(fraction: float, digits: int = 3) -> str:
    """A fraction in [0, 1] as a percentage, ``0.9418 -> 94.2 %`` (100 % only when exactly 1)."""
    if _bad(fraction):
        return MISSING
    p = 100.0 * float(fraction)
    if p == 100.0 or p == 0.0:
        return f"{p:.0f}{NBSP}%"
    text = sig(p, digits)
    if text in ("100", "100.0", "100.00"):  # never round a shortfall up to 100 %
        text = f"{math.floor(p * 10) / 10:.1f}"
    return f"{text}{NBSP}%"


def auc(x: float) -> str:
    """An AUC (or any score in [0, 1]) to three decimals."""
    return MISSING if _bad(x) else f"{float(x):.3f}"


def utc(start: datetime | None, t_s: float) -> str:
    """The UTC instant ``t_s`` seconds after ``start`` (``2017-05-22 03:12:45``).

    Mission time is uniform (TT) seconds from the start; UTC differs from it only by leap
    seconds inserted during the run (none since 2017-01-01).
    """
    if start is None or _bad(t_s) or math.isinf(float(t_s)):
        return MISSING
    when = start.astimezone(timezone.utc) + timedelta(seconds=float(t_s))
    when = (when + timedelta(microseconds=500_000)).replace(microsecond=0)  # to the nearest second, as mission_time
    return when.strftime("%Y-%m-%d %H:%M:%S")


def mission_time(t_s: float) -> str:
    """Mission elapsed time, ``T+03:12:45`` or ``T+2 d 03:12:45``."""
    if _bad(t_s):
        return MISSING
    total = int(round(float(t_s)))
    days, rest = divmod(total, 86400)
    h, rest = divmod(rest, 3600)
    m, s = divmod(rest, 60)
    clock = f"{h:02d}:{m:02d}:{s:02d}"
    return f"T+{days}{NBSP}d{NBSP}{clock}" if days else f"T+{clock}"


def celsius(x: float, decimals: int = 2) -> str:
    """A temperature to a fixed number of decimals (``4.00 °C``, ``27.998 -> 28.00 °C``)."""
    if _bad(x) or abs(float(x)) >= 1e4:
        return quantity(x, "°C")
    return f"{float(x):.{decimals}f}{NBSP}°C".replace("-", "−")


def plain(x: float, digits: int = 4) -> str:
    """Like :func:`sig` but without trailing zeros: ``2.0 -> "2"``, ``1.25 -> "1.25"``."""
    text = sig(x, digits)
    if "." in text and "×" not in text:
        text = text.rstrip("0").rstrip(".")
    return text


def _yes_no(x) -> str:
    return MISSING if _bad(x) else ("yes" if bool(x) else "no")


def _integer(x) -> str:
    return count(x)


# Named columns: (label, formatter). Others are recognised by their unit suffix.
COLUMNS: dict[str, tuple[str, Callable]] = {
    "recalibrations": ("recalibrations", _integer),
    "aligned_fraction": ("aligned", percent),
    "handed_on_fraction": ("handed on by the policy (sac_mission's fallback)", percent),
    "alignment_auc": ("modified AUC of alignment times", auc),
    "auc": ("modified AUC", auc),
    "uptime": ("uptime (pair rate ≥ 90 % of nominal)", percent),
    "pass_uptime": ("uptime during passes", percent),
    "min_state_of_charge": ("lowest state of charge", percent),
    "state_of_charge": ("state of charge", percent),
    "pairs_delivered_in_passes": ("pairs delivered in passes", lambda v: count(v, "pairs")),
    "pairs_delivered": ("pairs delivered", lambda v: count(v, "pairs")),
    "secure_bits_per_day": ("secure key per day (finite, one block per pass)", lambda v: count(v, "bits")),
    "secure_bits_asymptotic_per_day": ("secure key per day (asymptotic)", lambda v: count(v, "bits")),
    "vibration_events": ("vibration events", _integer),
    "trials": ("trials", _integer),
    "attempts": ("attempts", _integer),
    "orbits": ("orbits", plain),
    "seed": ("seed", lambda v: MISSING if _bad(v) else str(int(v))),
    "orbit": ("orbit", lambda v: MISSING if _bad(v) else str(int(v))),
    "trial": ("trial", lambda v: MISSING if _bad(v) else str(int(v))),
    "aligned": ("aligned", _yes_no),
    "moves": ("moves", _integer),
    "measurements": ("measurements", _integer),
    "mean_moves": ("moves (mean)", lambda v: sig(v, 3)),
    "mean_measurements": ("measurements (mean)", lambda v: sig(v, 3)),
    "brightness_rel": ("brightness / max", lambda v: sig(v, 3)),
    "efficiency": ("coupling efficiency η", lambda v: sig(v, 3)),
    "delta_k_per_m": ("Δk", lambda v: quantity(v, "rad/m")),
    "recal_per_orbit": ("recalibrations per orbit", lambda v: sig(v, 3)),
}

# Unit suffixes: (suffix, unit shown, formatter).
_SUFFIXES: tuple[tuple[str, str, Callable], ...] = (
    ("_Wh_per_orbit", "Wh/orbit", lambda v: quantity(v, "Wh")),
    ("_per_orbit", "per orbit", lambda v: sig(v)),
    ("_s", "", duration),
    ("_Wh", "", energy),
    ("_W", "", lambda v: quantity(v, "W")),
    ("_C", "", lambda v: celsius(v)),
    ("_K", "", lambda v: quantity(v, "K")),
    ("_deg", "", lambda v: quantity(v, "°")),
    ("_um", "", lambda v: quantity(v, "µm")),
    ("_nm", "", lambda v: quantity(v, "nm", 5)),
    ("_hz", "", lambda v: quantity(v, "/s")),
    ("_Hz", "", lambda v: quantity(v, "/s")),
    ("_mW", "", lambda v: quantity(v, "mW")),
    ("_km", "", lambda v: quantity(v, "km")),
    ("_m", "", lambda v: quantity(v, "m")),
)


def label(column: str) -> str:
    """The header a reader sees for a column name: words, not identifiers."""
    if column in COLUMNS:
        return COLUMNS[column][0]
    name = column
    for suffix, _, _ in _SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            name = name[: -len(suffix)]
            break
    return name.replace("_", " ")


def formatter(column: str) -> Callable | None:
    """The formatter for a column name, or None when its name says nothing about it."""
    if column in COLUMNS:
        return COLUMNS[column][1]
    for suffix, _, fn in _SUFFIXES:
        if column.endswith(suffix) and len(column) > len(suffix):
            return fn
    return None


def format_value(column: str, value) -> str:
    """One cell as text, by its column's name (numbers without a known unit: 4 significant figures)."""
    fn = formatter(column)
    if isinstance(value, str):
        return value
    if fn is not None:
        try:
            return fn(value)
        except (TypeError, ValueError):
            return str(value)
    if isinstance(value, (bool, np.bool_)):
        return _yes_no(value)
    if isinstance(value, (int, np.integer)):
        return count(float(value))
    if isinstance(value, (float, np.floating)):
        return sig(float(value), 4)
    return MISSING if value is None else str(value)


def format_column(column: str, values) -> list[str]:
    """A column's cells as text, in one unit for the whole column where the unit is chosen (times, energies)."""
    values = list(values)
    fn = formatter(column)
    together = durations if fn is duration else energies if fn is energy else None
    if together is not None:
        try:
            shown = together([math.nan if isinstance(v, str) else v for v in values])
            return [v if isinstance(v, str) else t for v, t in zip(values, shown, strict=True)]
        except (TypeError, ValueError):
            pass
    return [format_value(column, v) for v in values]


def format_table(frame: pd.DataFrame, labels: bool = True) -> pd.DataFrame:
    """A copy of ``frame`` with every cell as formatted text and, if ``labels``, readable headers."""
    out = pd.DataFrame({c: format_column(str(c), frame[c].tolist()) for c in frame.columns}, index=frame.index)
    if labels:
        out.columns = [label(str(c)) for c in frame.columns]
    return out


def text_table(frame: pd.DataFrame, blank: str = "-") -> str:
    """``frame`` for a terminal: every cell formatted with its unit (``7.20 min``, ``91.7 %``), headers kept as names.

    Plain spaces instead of no-break ones and ASCII minus signs, so that the text pastes and greps;
    a missing value prints as ``blank``.
    """
    cells = format_table(frame, labels=False)
    text = cells.replace({MISSING: blank}).to_string(index=False)
    return text.replace(NBSP, " ").replace("\u2009", " ").replace("−", "-")
