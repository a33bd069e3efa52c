"""Secure key per pass: the pass table's geometry, the link, the controller's pair rate and BBM92.

Post-processing of a run (the key does not feed back into the mission): for each pass, the
station's slant range and elevation and the Sun's elevation there are sampled every
``link.qkd.sample_s`` (at the midpoints of equal sub-intervals of the pass); the link
(:mod:`mission.link.downlink`) gives each arm's efficiency and noise at those samples; the
controller's delivered pair rate (photons into the fibre, the engine's ``photon_rate x eta``)
is the engine's own, step by step (:attr:`mission.engine.run.MissionResult.pass_rates`: every
``mission.step_s`` step that overlaps a pass, each held over its step); :mod:`mission.qkd.bbm92`
turns the rates into coincidences, the QBER and the key of the pass as one block. The engine's
summary calls :func:`mission_key` at the end of each run, so sweeps (which keep no timeline)
report the key too.

**Which pass makes key.**

- *Single downlink*: one photon is detected on board and the other sent to one station. When
  several stations see the satellite, it serves the one where it stands highest; a pass's block
  is the time its station is served (``keyed_s``), so no second is counted twice.
- *Dual downlink*: the block is the time both stations of ``link.dual_stations`` see the
  satellite. It is booked on the first station's pass; the second station's overlapping pass
  shows its arm's loss and no key.

The pair rate is exact to the engine's step (30 s); the geometry to the orbit's accuracy; the
link samples (10 s) are midpoints, so a block's length is exact and its loss is the
midpoint rule's.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..constants import SECONDS_PER_DAY
from ..link.downlink import Arm, downlink_arm, link_wavelength_nm, loss_dB, onboard_arm
from ..qkd.bbm92 import asymptotic_key_bits, counts, finite_key_bits, qber
from .passes import pass_frame, pass_table

if TYPE_CHECKING:
    from ..engine.orbitdata import OrbitData
    from ..scenario import Scenario

__all__ = [
    "PassGeometry",
    "pass_geometry",
    "sun_elevation_deg",
    "block_key",
    "key_table",
    "key_per_day",
    "mission_key",
    "mission_passes",
    "pass_table_with_key",
    "rates_of",
    "link_loss_samples",
    "plot_key",
    "KEY_COLUMNS",
    "CONTROLLER_KEY_COLUMNS",
    "WINDOW_FACTORS",
]

#: Per-pass columns that do not depend on the controller.
KEY_COLUMNS = ["arm_loss_culmination_dB", "arm_loss_mean_dB", "keyed_s", "partner", "partner_loss_mean_dB"]
#: Per-pass columns of each controller (suffixed ``_<controller>``).
CONTROLLER_KEY_COLUMNS = ["coincidences", "qber", "sifted_bits", "secure_bits_asymptotic", "secure_bits", "window_ns"]
#: The coincidence windows tried per pass when ``link.qkd.optimise_window`` (times the set window).
WINDOW_FACTORS = np.geomspace(0.1, 10.0, 21)


@dataclass(frozen=True)
class PassGeometry:
    """The samples of every pass (controller-independent): times, weights and each station's view.

    Attributes:
        t_s: sample times of all passes, concatenated [s].
        dt_s: the time each sample stands for [s].
        bounds: ``(first, stop)`` sample indices of each pass.
        elevation_deg, range_m, sun_elevation_deg: each station's view at each sample, (n_stations, M).
        culmination_elevation_deg, culmination_range_m, culmination_sun_deg: the pass's own station at culmination.
    """

    t_s: np.ndarray
    dt_s: np.ndarray
    bounds: list[tuple[int, int]]
    elevation_deg: np.ndarray
    range_m: np.ndarray
    sun_elevation_deg: np.ndarray
    culmination_elevation_deg: np.ndarray
    culmination_range_m: np.ndarray
    culmination_sun_deg: np.ndarray


_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def sun_elevation_deg(scenario: Scenario, t_s: np.ndarray, step_s: float = 60.0) -> np.ndarray:
    """The Sun's elevation at each station at ``t_s`` [deg], shape (n_stations, len(t_s)).

    Geometric (no refraction), from skyfield with the IAU 2000B nutation, at every ``step_s``
    and interpolated between (the Sun climbs at most 0.25 deg a minute: the interpolation is
    good to millidegrees, and only the twilight band of :func:`mission.link.background.sky_radiance`
    is sensitive to it).
    """
    from skyfield.api import wgs84
    from skyfield.nutationlib import iau2000b_radians

    from ..orbit.ephemeris import load_ephemeris, load_timescale, start_time

    t_s = np.asarray(t_s, float)
    out = np.zeros((len(scenario.stations), len(t_s)))
    if len(t_s) == 0:
        return out
    knots = np.unique(np.concatenate([np.floor(t_s / step_s), np.ceil(t_s / step_s)])) * step_s
    t0 = start_time(scenario.orbit)
    t = load_timescale().tt_jd(t0.whole, t0.tt_fraction + knots / SECONDS_PER_DAY)
    t._nutation_angles_radians = iau2000b_radians(t)
    eph = load_ephemeris()
    sun = eph["sun"] - eph["earth"]
    for k, st in enumerate(scenario.stations):
        site = wgs84.latlon(st.latitude_deg, st.longitude_deg, elevation_m=st.altitude_m)
        alt = (sun - site).at(t).altaz()[0].degrees
        out[k] = np.interp(t_s, knots, alt)
    return out


def station_views(scenario: Scenario, fixed_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each station's geometric elevation [deg] and range [m] of Earth-fixed satellite positions, (n_stations, N).

    The station on the WGS84 ellipsoid (skyfield's ``wgs84``), the elevation above its ellipsoid-normal
    horizon (:func:`~mission.orbit.geometry.enu_elevation_deg`), as the orbit's own pass search has it.
    """
    from ..orbit.geometry import enu_elevation_deg
    from ..orbit.track import station_frames, topocentric_views_m

    enu = topocentric_views_m(station_frames(scenario.stations), fixed_m)
    return enu_elevation_deg(enu), np.linalg.norm(enu, axis=-1)


def pass_geometry(scenario: Scenario, orbit: OrbitData, passes: pd.DataFrame) -> PassGeometry:
    """Sample every pass of ``passes`` (a :func:`~.passes.pass_frame`) for the link; cached per orbit and pass list.

    The satellite is where the run's record has it (:meth:`~mission.engine.orbitdata.OrbitData.fixed_position_at`,
    interpolated between the orbit's samples): nothing is propagated again.
    """

    key = ("geometry", tuple(passes.rise_s), tuple(passes.set_s), scenario.link.qkd.sample_s)
    store = _CACHE.setdefault(orbit, {})
    if key in store:
        return store[key]
    step = scenario.link.qkd.sample_s
    grids, weights, bounds, k = [], [], [], 0
    for a, b in zip(passes.rise_s, passes.set_s, strict=True):
        n = max(1, int(np.ceil((b - a) / step - 1e-9)))
        dt = (b - a) / n
        grids.append(a + dt * (np.arange(n) + 0.5))
        weights.append(np.full(n, dt))
        bounds.append((k, k + n))
        k += n
    culm = passes.culmination_s.to_numpy(float)
    t = np.concatenate(grids + [culm]) if grids else np.array([])
    n_st = len(scenario.stations)
    if len(t):
        el, rng = station_views(scenario, orbit.fixed_position_at(t))
        sun = sun_elevation_deg(scenario, t)
    else:
        el = rng = sun = np.zeros((n_st, 0))
    m = k
    names = [s.name for s in scenario.stations]
    idx = [names.index(name) for name in passes.station]
    cols = np.arange(m, m + len(culm))
    geo = PassGeometry(
        t[:m], np.concatenate(weights) if weights else np.array([]), bounds, el[:, :m], rng[:, :m], sun[:, :m], el[idx, cols], rng[idx, cols], sun[idx, cols]
    )
    if len(store) > 8:  # a long-lived orbit asked for many pass lists: keep the newest only
        store.clear()
    store[key] = geo
    return geo


def _held(t_samples: np.ndarray, values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Each sample held until the next (the first also before it)."""
    if len(t_samples) == 0:
        return np.zeros_like(t)
    i = np.clip(np.searchsorted(t_samples, t, side="right") - 1, 0, len(t_samples) - 1)
    return values[i]


def block_key(scenario: Scenario, rate_hz: np.ndarray, dt_s: np.ndarray, arm_a: Arm, arm_b: Arm) -> dict:
    """One block's coincidences, QBER, sifted and secure bits (the best window if ``optimise_window``).

    Args:
        scenario: the scenario (its ``link.qkd``).
        rate_hz: pairs per second into the fibre at each sample of the block.
        dt_s: the time each sample stands for [s].
        arm_a, arm_b: the two detection arms at those samples.
    """
    q = scenario.link.qkd
    factors = WINDOW_FACTORS if q.optimise_window else np.array([1.0])
    windows = q.coincidence_window_ns * 1e-9 * factors
    jitter = float(np.hypot(arm_a.jitter_s, arm_b.jitter_s))
    c = counts(
        rate_hz[None, :],
        arm_a.efficiency[None, :],
        arm_b.efficiency[None, :],
        arm_a.noise_hz[None, :],
        arm_b.noise_hz[None, :],
        windows[:, None],
        jitter,
        q.intrinsic_qber,
        arm_a.dead_time_s,
        arm_b.dead_time_s,
        arm_a.detectors,
        arm_b.detectors,
    )
    coinc = (c.total * dt_s[None, :]).sum(axis=1)
    err = (c.errors * dt_s[None, :]).sum(axis=1)
    e = qber(coinc, err)
    finite = np.asarray(finite_key_bits(0.5 * coinc, e, q.ec_efficiency, q.eps_sec, q.eps_cor))
    asym = asymptotic_key_bits(coinc, e, q.ec_efficiency)
    best = int(np.lexsort((asym, finite))[-1])  # the most finite key; among ties, the most asymptotic
    if finite[best] <= 0.0 and asym[best] <= 0.0:  # no key at any window: report the set one
        best = int(np.argmin(np.abs(np.log(factors))))
    return {
        "coincidences": float(coinc[best]),
        "qber": float(e[best]),
        "sifted_bits": 0.5 * float(coinc[best]),
        "secure_bits_asymptotic": float(asym[best]),
        "secure_bits": float(finite[best]),
        "window_ns": float(windows[best] * 1e9),
    }


def _arms(scenario: Scenario, geo: PassGeometry) -> list[Arm]:
    """Every station's arm at every sample."""
    lam = link_wavelength_nm(scenario.link, scenario.source.pump.wavelength_nm)
    return [
        downlink_arm(scenario.link, st.name, st.altitude_m, lam, geo.range_m[k], geo.elevation_deg[k], geo.sun_elevation_deg[k], st.min_elevation_deg)
        for k, st in enumerate(scenario.stations)
    ]


def _sub(arm: Arm, mask: np.ndarray) -> Arm:
    return Arm(arm.efficiency[mask], arm.noise_hz[mask], arm.detectors, arm.dead_time_s, arm.jitter_s)


def _dual_pair(scenario: Scenario) -> tuple[int, int] | None:
    names = [s.name for s in scenario.stations]
    pair = scenario.link.dual_stations or tuple(names[:2])
    if len(pair) != 2 or any(p not in names for p in pair):
        return None
    return names.index(pair[0]), names.index(pair[1])


def key_table(scenario: Scenario, orbit: OrbitData, passes: pd.DataFrame, rates: dict[str, tuple[np.ndarray, np.ndarray]]) -> pd.DataFrame:
    """Per pass (the rows of ``passes``): the arm's loss, the block's length and, per controller, its key.

    Args:
        scenario: the scenario (``link``, ``stations``).
        orbit: the run's orbit (the cache key of the geometry).
        passes: :func:`~.passes.pass_frame` (station, rise_s, culmination_s, set_s).
        rates: controller -> ``(step starts [s], pair_rate_hz)`` of its run (:func:`rates_of`), each held
            until the next.
    """
    geo = pass_geometry(scenario, orbit, passes)
    names = [s.name for s in scenario.stations]
    arms = _arms(scenario, geo)
    lam = link_wavelength_nm(scenario.link, scenario.source.pump.wavelength_nm)
    in_view = np.array([a.efficiency > 0 for a in arms]) if arms else np.zeros((0, len(geo.t_s)), bool)
    elev = np.where(in_view, geo.elevation_deg, -np.inf)
    dual = _dual_pair(scenario) if scenario.link.mode == "dual" else None
    held = {name: _held(t, r, geo.t_s) for name, (t, r) in rates.items()}
    rows = []
    for i, (station, (lo, hi)) in enumerate(zip(passes.station, geo.bounds, strict=True)):
        k = names.index(station)
        sl = slice(lo, hi)
        own = arms[k]
        dt = geo.dt_s[sl]
        culm = downlink_arm(
            scenario.link,
            station,
            scenario.stations[k].altitude_m,
            lam,
            geo.culmination_range_m[i : i + 1],
            geo.culmination_elevation_deg[i : i + 1],
            geo.culmination_sun_deg[i : i + 1],
            0.0,
        )
        eta = own.efficiency[sl]
        row: dict = {
            "arm_loss_culmination_dB": float(loss_dB(culm.efficiency)[0]),
            "arm_loss_mean_dB": float(loss_dB(np.dot(eta, dt) / dt.sum())) if dt.sum() > 0 else float("nan"),
            "partner": "",
            "partner_loss_mean_dB": float("nan"),
        }
        a_arm: Arm | None
        b_arm: Arm | None
        if dual is None:
            mask = in_view[k, sl] & (np.argmax(elev[:, sl], axis=0) == k)
            a_arm, b_arm = onboard_arm(scenario.link.onboard, int(mask.sum())), _sub(own, np.r_[sl][mask])
        elif k == dual[0]:
            partner = dual[1]
            mask = in_view[k, sl] & in_view[partner, sl]
            a_arm, b_arm = _sub(own, np.r_[sl][mask]), _sub(arms[partner], np.r_[sl][mask])
            pd_t = dt[mask]
            row["partner"] = names[partner]
            row["partner_loss_mean_dB"] = float(loss_dB(np.dot(b_arm.efficiency, pd_t) / pd_t.sum())) if mask.any() else float("nan")
        else:
            mask = np.zeros(hi - lo, bool)
            a_arm = b_arm = None
        row["keyed_s"] = float(dt[mask].sum())
        for name, r in held.items():
            if a_arm is None or b_arm is None:
                vals = {c: float("nan") for c in CONTROLLER_KEY_COLUMNS}
            elif not mask.any():
                vals = {c: 0.0 for c in CONTROLLER_KEY_COLUMNS}
                vals["qber"] = vals["window_ns"] = float("nan")
            else:
                vals = block_key(scenario, r[sl][mask], dt[mask], a_arm, b_arm)
            row.update({f"{c}_{name}": v for c, v in vals.items()})
        rows.append(row)
    cols = KEY_COLUMNS + [f"{c}_{n}" for n in rates for c in CONTROLLER_KEY_COLUMNS]
    return pd.DataFrame(rows, columns=cols, index=passes.index)


def key_per_day(table: pd.DataFrame, controller: str, duration_s: float, column: str = "secure_bits") -> float:
    """A controller's secure bits per day over the run (blocks summed; a day = 86 400 s)."""
    col = f"{column}_{controller}"
    if col not in table or not duration_s > 0:
        return float("nan")
    return float(np.nansum(table[col].to_numpy(float))) * SECONDS_PER_DAY / duration_s


def mission_passes(scenario: Scenario, orbit: OrbitData, duration_s: float) -> pd.DataFrame:
    """The pass frame of a run (:func:`~.passes.pass_frame`), computed once per orbit and span."""
    store = _CACHE.setdefault(orbit, {})
    key = ("passes", duration_s)
    if key not in store:
        store[key] = pass_frame(scenario, orbit, duration_s)
    return store[key]


def mission_key(scenario: Scenario, orbit: OrbitData, controller: str, pass_rates, duration_s: float) -> tuple[dict, pd.DataFrame]:
    """A run's secure key: ``secure_bits`` (finite, summed over the blocks), and per day finite and asymptotic;
    with the per-pass :func:`key_table` it sums (the run keeps it: the report's pass table reads it,
    :func:`pass_table_with_key`, instead of computing every block again).

    Args:
        scenario: the scenario.
        orbit: the run's orbit.
        controller: the controller's name (the column suffix).
        pass_rates: the engine's ``(step starts [s], pair rates [1/s])`` of the steps in passes.
        duration_s: the run's length [s].
    """
    passes = mission_passes(scenario, orbit, duration_s)
    table = key_table(scenario, orbit, passes, {controller: _as_arrays(pass_rates)})
    return {
        "secure_bits": float(np.nansum(table[f"secure_bits_{controller}"].to_numpy(float))),
        "secure_bits_per_day": key_per_day(table, controller, duration_s),
        "secure_bits_asymptotic_per_day": key_per_day(table, controller, duration_s, "secure_bits_asymptotic"),
    }, table


def _as_arrays(pass_rates) -> tuple[np.ndarray, np.ndarray]:
    t, r = pass_rates
    return np.asarray(t, float), np.asarray(r, float)


def pass_table_with_key(scenario: Scenario, orbit: OrbitData, timeline: pd.DataFrame, results, duration_s: float) -> pd.DataFrame:
    """The pass table (:func:`~.passes.pass_table`) with the link and key columns of :func:`key_table`.

    Each run's own per-pass table (``MissionResult.pass_key``, made by :func:`mission_key` for its
    summary) is used where every run has one for these passes; otherwise the blocks are computed here.
    """
    passes = pass_table(scenario, orbit, timeline, [r.controller for r in results], duration_s)
    tables: list[pd.DataFrame] = [t for r in results if (t := getattr(r, "pass_key", None)) is not None and t.index.equals(passes.index)]
    if results and len(tables) == len(results):
        key = pd.concat([tables[0][KEY_COLUMNS], *(t.drop(columns=KEY_COLUMNS) for t in tables)], axis=1)
    else:
        key = key_table(scenario, orbit, passes, rates_of(results))
    return pd.concat([passes, key], axis=1)


def rates_of(results) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Controller -> the engine's pass pair rates, from mission results."""
    return {r.controller: _as_arrays(r.pass_rates) for r in results}


def link_loss_samples(scenario: Scenario, orbit: OrbitData, passes: pd.DataFrame) -> pd.DataFrame:
    """Every pass sample of every station's own arm: station, elevation, range and link loss (for the figure)."""
    geo = pass_geometry(scenario, orbit, passes)
    arms = _arms(scenario, geo)
    names = [s.name for s in scenario.stations]
    cols = ["station", "elevation_deg", "range_km", "loss_dB", "sun_elevation_deg"]
    if not len(passes):
        return pd.DataFrame(columns=cols)
    # One frame from the passes' samples end to end (a year has ~3 000 passes: a frame each cost ~5 s).
    station_of, pick = [], []
    for station, (lo, hi) in zip(passes.station, geo.bounds, strict=True):
        k = names.index(station)
        idx = np.arange(lo, hi)[arms[k].efficiency[lo:hi] > 0]
        station_of.append(np.full(len(idx), k))
        pick.append(idx)
    rows, at = np.concatenate(station_of), np.concatenate(pick)
    eta = np.stack([a.efficiency for a in arms])[rows, at]
    return pd.DataFrame(
        {
            "station": np.array(names, dtype=object)[rows] if len(rows) else np.array([], dtype=object),
            "elevation_deg": geo.elevation_deg[rows, at],
            "range_km": geo.range_m[rows, at] / 1e3,
            "loss_dB": loss_dB(eta),
            "sun_elevation_deg": geo.sun_elevation_deg[rows, at],
        }
    )


def plot_key(scenario: Scenario, orbit: OrbitData, table: pd.DataFrame, controllers: Sequence[str], out: Path) -> Path:
    """Two panels: each station's link loss vs elevation (every pass sample), and the secure key of each pass."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .files import save_figure
    from .roc import controller_label
    from .timeline import station_color

    names = [s.name for s in scenario.stations]
    samples = link_loss_samples(scenario, orbit, table)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.6))
    for k, name in enumerate(names):
        s = samples[samples.station == name]
        if len(s):
            ax.plot(s.elevation_deg, s.loss_dB, ".", ms=3, color=station_color(k), label=name)
    ax.set_xlabel("elevation [°]")
    ax.set_ylabel("downlink loss, one arm [dB]")
    ax.invert_yaxis()
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, frameon=False)
    ax.set_title("link loss vs elevation (detectors included)")
    for j, name in enumerate(controllers):
        col = f"secure_bits_{name}"
        if col not in table:
            continue
        bits = table[col].to_numpy(float)
        keep = np.isfinite(bits)
        color = "k" if name == "oracle" else f"C{j % 10}"
        bx.plot(
            table.rise_s.to_numpy(float)[keep] / 3600,
            np.maximum(bits[keep], 0.5),
            "o",
            ms=4,
            mfc="none",
            color=color,
            label=controller_label(name) if name != "oracle" else "oracle",
        )
    bx.set_yscale("log")
    # plain tick labels, no minor ticks: mathtext labels and minor ticks were most of the figure's time
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    bx.yaxis.set_major_locator(LogLocator(base=10.0, numticks=12))
    bx.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    bx.yaxis.set_minor_locator(NullLocator())
    bx.set_xlabel("pass rise, mission time [h]")
    bx.set_ylabel("secure key of the pass (finite, one block) [bits]")
    bx.grid(alpha=0.3)
    bx.legend(fontsize=8, frameon=False)
    bx.set_title(f"key per pass ({scenario.link.mode} downlink); no key drawn at 0.5")
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.12, top=0.92, wspace=0.22)  # (tight_layout: 2x the time)
    return save_figure(out, fig)
