"""The satellite's track on a time grid, and the eclipses and ground passes found on it.

:func:`compute_track` propagates the orbit with SGP4 (through skyfield) over a whole time
array at once, adds the Sun from DE421, the sunlit fraction (conical shadow with penumbra),
the beta angle and the stations' elevations. :func:`eclipse_intervals`, :func:`passes` and
:func:`events` then find the crossings, refined between samples, that a discrete-event
engine turns into events. Time is in seconds from the simulation start (``start_utc``),
uniform (TT) seconds.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Iterator, Sequence
from datetime import timezone
from typing import NamedTuple

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..errors import MissionError
from .config import OrbitConfig, StationConfig
from .ephemeris import load_ephemeris, load_timescale, satellite_from_config, start_time
from .geometry import (
    beta_angle_deg,
    enu_basis,
    enu_elevation_deg,
    shadow_angles_rad,
    topocentric_enu_m,
    visible_disc_fraction,
)

__all__ = [
    "OrbitTrack",
    "Pass",
    "OrbitEvent",
    "satellite_from_config",
    "start_time",
    "compute_track",
    "iter_tracks",
    "eclipse_intervals",
    "penumbra_intervals",
    "passes",
    "events",
    "station_frames",
    "topocentric_views_m",
]

# Samples per skyfield call: caps the temporaries (a few kB per sample) near 100 MB.
_BLOCK_SAMPLES = 20_000


def sgp4_message(geo, index: int) -> str:
    """skyfield's SGP4 error message for sample ``index``, once (``geo.message`` holds one per time sample)."""
    message = getattr(geo, "message", None)
    if message is None or isinstance(message, str):
        return message or "no message"
    items = list(np.atleast_1d(message))
    text = items[index] if index < len(items) else next((m for m in items if m), None)
    return str(text) if text else "no message"


@dataclasses.dataclass(frozen=True, eq=False)
class OrbitTrack:
    """The orbit sampled on a time grid (arrays share the sample axis; vectors are GCRS).

    Attributes:
        t_s: sample times from the simulation start, shape (N,) [s].
        position_m: geocentric satellite position, GCRS, shape (N, 3) [m].
        velocity_m_s: geocentric satellite velocity, GCRS, shape (N, 3) [m/s].
        sun_position_m: geocentric geometric Sun position, shape (N, 3) [m].
        sunlit_fraction: visible fraction of the solar disc, shape (N,), in [0, 1].
        beta_deg: beta angle (Sun above the orbit plane), shape (N,) [deg].
        altitude_m: geodetic height above the WGS84 ellipsoid, shape (N,) [m].
        elevation_deg: each station's geometric elevation of the satellite, (n_stations, N) [deg].
        topocentric_m: station-to-satellite vectors in each station's east/north/up axes,
            (n_stations, N, 3) [m]; ``range_m`` and ``azimuth_deg`` derive from it.
        period_s: orbital period from the SGP4 mean motion, ``2 pi / n`` [s].
        station_names: the stations' names, in the order of ``elevation_deg``.
        min_elevation_deg: each station's minimum usable elevation [deg].
        start_utc: the UTC instant of ``t_s = 0``, ISO 8601.
        fixed_position_m: geocentric satellite position in the Earth-fixed frame (ITRS), shape (N, 3) [m]:
            the ground track and the CZML.
    """

    t_s: np.ndarray
    position_m: np.ndarray
    velocity_m_s: np.ndarray
    sun_position_m: np.ndarray
    sunlit_fraction: np.ndarray
    beta_deg: np.ndarray
    altitude_m: np.ndarray
    elevation_deg: np.ndarray
    topocentric_m: np.ndarray
    period_s: float
    station_names: tuple[str, ...] = ()
    min_elevation_deg: tuple[float, ...] = ()
    start_utc: str = ""
    fixed_position_m: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.t_s)

    @property
    def range_m(self) -> np.ndarray:
        """Station-to-satellite distance, (n_stations, N) [m]."""
        return np.linalg.norm(self.topocentric_m, axis=-1)

    @property
    def azimuth_deg(self) -> np.ndarray:
        """Azimuth of the satellite from each station, clockwise from north, (n_stations, N) [deg]."""
        return np.degrees(np.arctan2(self.topocentric_m[..., 0], self.topocentric_m[..., 1])) % 360.0


class Pass(NamedTuple):
    """One pass of the satellite above a station's minimum elevation."""

    start_s: float  #: rise above the minimum elevation [s] (the track start if already up)
    end_s: float  #: set below it [s] (the track end if still up)
    max_elevation_deg: float  #: culmination elevation [deg]
    in_eclipse: bool  #: the satellite is in shadow (sunlit fraction < 0.5) for most of the pass
    station_index: int = 0  #: row of ``OrbitTrack.elevation_deg``
    culmination_s: float = math.nan  #: time of the highest elevation [s] (refined between samples as the elevation is)

    @property
    def duration_s(self) -> float:
        """Time above the minimum elevation [s]."""
        return self.end_s - self.start_s


class OrbitEvent(NamedTuple):
    """An orbit event for the engine: ``kind`` is eclipse_start/eclipse_end/pass_start/pass_end."""

    t_s: float
    kind: str
    detail: str  #: the station's name for pass events, "" for eclipse events


# --- propagation --------------------------------------------------------------------------


def station_frames(stations: Sequence[StationConfig]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each station's Earth-fixed (ITRS) position on the WGS84 ellipsoid [m] (skyfield's ``wgs84``) and its
    east/north/up basis (:func:`~mission.orbit.geometry.enu_basis`)."""
    from skyfield.api import wgs84

    return [(wgs84.latlon(s.latitude_deg, s.longitude_deg, elevation_m=s.altitude_m).itrs_xyz.m, enu_basis(s.latitude_deg, s.longitude_deg)) for s in stations]


def topocentric_views_m(frames: Sequence[tuple[np.ndarray, np.ndarray]], sat_ecef_m: np.ndarray) -> np.ndarray:
    """The station-to-satellite vectors in each station's east/north/up axes, (n_stations, N, 3) [m]:
    :func:`~mission.orbit.geometry.topocentric_enu_m` for each of :func:`station_frames`."""
    enu = np.zeros((len(frames), len(sat_ecef_m), 3))
    for k, (r, basis) in enumerate(frames):
        enu[k] = topocentric_enu_m(sat_ecef_m, r, basis)
    return enu


class _Propagator:
    """The satellite, the start instant and the stations, set up once for many time arrays."""

    def __init__(self, cfg: OrbitConfig, stations: Sequence[StationConfig]):

        cfg.validate("orbit")  # a config built in code, not parsed, is checked here
        self.satellite = satellite_from_config(cfg)
        self.t0 = start_time(cfg, self.satellite)
        eph = load_ephemeris()
        self.sun = eph["sun"] - eph["earth"]
        self.stations = tuple(stations)
        self.station_frames = station_frames(self.stations)
        self.period_s = 2.0 * math.pi / self.satellite.model.no_kozai * 60.0
        self.start_utc = self.t0.utc_datetime().astimezone(timezone.utc).isoformat().replace("+00:00", "Z")

    def track(self, t_s: np.ndarray) -> OrbitTrack:
        t_s = np.asarray(t_s, dtype=float)
        if t_s.ndim != 1 or len(t_s) == 0:
            raise ValueError(f"t_s must be a non-empty 1-D array of seconds, got shape {t_s.shape}")
        blocks = [self._block(t_s[i : i + _BLOCK_SAMPLES]) for i in range(0, len(t_s), _BLOCK_SAMPLES)]
        pos, vel, sun, alt = (np.concatenate(col, axis=-1) for col in list(zip(*blocks))[:4])
        enu = np.concatenate([b[4] for b in blocks], axis=1)
        fixed_m = np.concatenate([b[5] for b in blocks], axis=0)
        pos_m, vel_m_s, sun_m = pos.T.copy(), vel.T.copy(), sun.T.copy()
        return OrbitTrack(
            t_s=t_s,
            position_m=pos_m,
            velocity_m_s=vel_m_s,
            sun_position_m=sun_m,
            sunlit_fraction=np.atleast_1d(visible_disc_fraction(*shadow_angles_rad(pos_m, sun_m))),
            beta_deg=np.atleast_1d(beta_angle_deg(pos_m, vel_m_s, sun_m)),
            altitude_m=alt,
            elevation_deg=enu_elevation_deg(enu),
            topocentric_m=enu,
            period_s=self.period_s,
            station_names=tuple(s.name for s in self.stations),
            min_elevation_deg=tuple(s.min_elevation_deg for s in self.stations),
            start_utc=self.start_utc,
            fixed_position_m=fixed_m,
        )

    def _block(self, t_s: np.ndarray):
        from skyfield.api import wgs84
        from skyfield.framelib import itrs
        from skyfield.nutationlib import iau2000b_radians

        ts = load_timescale()
        t = ts.tt_jd(self.t0.whole, self.t0.tt_fraction + t_s / SECONDS_PER_DAY)
        # IAU 2000B nutation (1 mas, ~1 cm here) instead of 2000A: 10x faster, as skyfield's
        # own almanac does (skyfield/almanac.py).
        t._nutation_angles_radians = iau2000b_radians(t)
        geo = self.satellite.at(t)
        pos = geo.position.m
        if not np.all(np.isfinite(pos)):
            bad = int(np.flatnonzero(~np.isfinite(pos).all(axis=0))[0])
            raise MissionError(
                f"SGP4 cannot propagate the orbit at t_s={t_s[bad]:.0f} ({sgp4_message(geo, bad)}); "
                "the orbit has decayed or the elements are unphysical: raise the altitude or shorten the run"
            )
        ecef_m = geo.frame_xyz(itrs).m.T
        enu = topocentric_views_m(self.station_frames, ecef_m)
        return (pos, geo.velocity.m_per_s, self.sun.at(t).position.m, np.atleast_1d(wgs84.height_of(geo).m), enu, ecef_m)


def _grid(start_s: float, end_s: float, step_s: float) -> np.ndarray:
    """Samples every ``step_s`` from ``start_s``, with ``end_s`` itself as the last sample."""
    n = max(1, math.ceil((end_s - start_s) / step_s - 1e-9))
    return np.minimum(start_s + step_s * np.arange(n + 1), end_s)


def _check_grid(duration_s: float, step_s: float) -> None:
    if not (duration_s > 0 and math.isfinite(duration_s)):
        raise ValueError(f"duration_s={duration_s!r}: must be a finite number > 0 [s]")
    if not (step_s > 0 and math.isfinite(step_s)):
        raise ValueError(f"step_s={step_s!r}: must be a finite number > 0 [s]")


def compute_track(cfg: OrbitConfig, stations: Sequence[StationConfig] = (), duration_s: float = SECONDS_PER_DAY, step_s: float = 30.0) -> OrbitTrack:
    """The track from ``t_s = 0`` to ``duration_s`` every ``step_s`` (the end included).

    Vectorised: SGP4, the frame rotations and the Sun are evaluated over the whole array
    (in blocks of 20,000 samples to cap memory); use :func:`iter_tracks` for long runs.
    """
    _check_grid(duration_s, step_s)
    return _Propagator(cfg, stations).track(_grid(0.0, duration_s, step_s))


def iter_tracks(
    cfg: OrbitConfig,
    stations: Sequence[StationConfig],
    duration_s: float,
    step_s: float = 30.0,
    chunk_s: float = SECONDS_PER_DAY,
) -> Iterator[OrbitTrack]:
    """Consecutive chunks of the track over ``[0, duration_s]``, each ``chunk_s`` long.

    Chunk k covers ``[k chunk_s, (k+1) chunk_s]`` on the same global grid; neighbours share
    their boundary sample, so every crossing is found in exactly one chunk.
    """
    _check_grid(duration_s, step_s)
    if not chunk_s >= step_s:
        raise ValueError(f"chunk_s={chunk_s!r}: must be >= step_s={step_s!r} [s]")
    prop = _Propagator(cfg, stations)
    grid = _grid(0.0, duration_s, step_s)
    per_chunk = max(1, int(round(chunk_s / step_s)))
    for i in range(0, len(grid) - 1, per_chunk):
        yield prop.track(grid[i : i + per_chunk + 1])


# --- crossings ----------------------------------------------------------------------------


def _local_poly(t: np.ndarray, y: np.ndarray, i: int) -> tuple[np.ndarray, float]:
    """The cubic through the samples around the bracket ``[t[i], t[i+1]]`` (fewer at the ends)."""
    lo, hi = max(0, i - 1), min(len(t), i + 3)
    tt = t[lo:hi] - t[i]
    return np.polyfit(tt, y[lo:hi], len(tt) - 1), t[i]


def _horner(coef: np.ndarray, x: float) -> float:
    """A polynomial (highest power first) at a scalar: np.polyval is 20x slower on scalars."""
    out = 0.0
    for c in coef.tolist():
        out = out * x + c
    return out


def _root_in_bracket(f: Callable[[float], float], t0: float, t1: float) -> float:
    f0, f1 = f(0.0), f(t1 - t0)
    if f0 == 0.0:
        return t0
    if f0 * f1 > 0:  # rounding at an end of the interpolant: fall back to the chord
        return t0 + (t1 - t0) * 0.5
    from scipy.optimize import brentq  # lazily: reading a scenario needs no scipy.optimize

    return t0 + brentq(f, 0.0, t1 - t0, xtol=1e-4)


def _level_crossing(t: np.ndarray, y: np.ndarray, i: int, level: float) -> float:
    """When the smooth signal ``y`` crosses ``level`` between samples i and i+1 (cubic interpolation)."""
    coef, _ = _local_poly(t, y, i)
    return _root_in_bracket(lambda tau: _horner(coef, tau) - level, t[i], t[i + 1])


class _Span(NamedTuple):
    start_s: float
    end_s: float
    start_clipped: bool
    end_clipped: bool


def _spans(t: np.ndarray, inside: np.ndarray, refine: Callable[[int], float]) -> list[_Span]:
    """Intervals where the boolean samples ``inside`` hold, with ends refined by ``refine(i)``."""
    out: list[_Span] = []
    if len(t) == 0:
        return out
    start, clipped = (float(t[0]), True) if inside[0] else (None, False)
    for i in np.flatnonzero(inside[1:] != inside[:-1]):
        tc = float(refine(int(i)))
        if inside[i + 1]:
            start, clipped = tc, False
        else:
            assert start is not None  # runs alternate: a run ends only after it began
            out.append(_Span(start, tc, clipped, False))
            start = None
    if start is not None:
        out.append(_Span(start, float(t[-1]), clipped, True))
    return out


def _shadow_angles(track: OrbitTrack) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return shadow_angles_rad(track.position_m, track.sun_position_m)


def _eclipse_spans(track: OrbitTrack, threshold: float) -> list[_Span]:
    if not 0.0 < threshold < 1.0:
        raise ValueError(f"threshold={threshold!r}: must be strictly between 0 and 1 (use penumbra_intervals)")
    a, b, c = _shadow_angles(track)
    t = track.t_s

    def refine(i: int) -> float:
        # The angles are smooth in time; the sunlit fraction is not (a 30 s step can span the
        # whole ~10 s penumbra), so interpolate the angles and evaluate the exact fraction.
        polys = [_local_poly(t, x, i)[0] for x in (a, b, c)]
        return _root_in_bracket(lambda tau: float(visible_disc_fraction(*(_horner(p, tau) for p in polys))) - threshold, t[i], t[i + 1])

    return _spans(t, track.sunlit_fraction < threshold, refine)


def eclipse_intervals(track: OrbitTrack, threshold: float = 0.5) -> list[tuple[float, float]]:
    """The intervals ``(start_s, end_s)`` where the sunlit fraction is below ``threshold``.

    With the default 0.5 an eclipse runs from mid-penumbra to mid-penumbra, which matches a
    cylindrical shadow (see ``design/orbit_shadow.md``). Crossings are refined by
    interpolating the shadow angles between samples; intervals are clipped at the track's ends.
    An eclipse shorter than one step (a grazing one at the critical beta) may be missed.
    """
    return [(s.start_s, s.end_s) for s in _eclipse_spans(track, threshold)]


def penumbra_intervals(track: OrbitTrack) -> list[tuple[float, float]]:
    """The intervals where the satellite is in the penumbra (``0 < sunlit fraction < 1``).

    The shadow (``c < a + b``, first contact) minus the umbra (``c < b - a``), each bounded
    on its own smooth margin; each eclipse gives an entry and an exit interval.
    """
    a, b, c = _shadow_angles(track)
    t = track.t_s
    shadow, umbra = ([(s.start_s, s.end_s) for s in _spans(t, m < 0, functools.partial(_level_crossing, t, m, level=0.0))] for m in (c - (a + b), c - (b - a)))
    out = []
    for start_s, end_s in shadow:
        for u0, u1 in (u for u in umbra if start_s <= u[0] and u[1] <= end_s):
            if u0 > start_s:
                out.append((start_s, u0))
            start_s = u1
        if end_s > start_s:
            out.append((start_s, end_s))
    return out


def _overlap_s(span: tuple[float, float], intervals: Sequence[tuple[float, float]]) -> float:
    return sum(max(0.0, min(span[1], e) - max(span[0], s)) for s, e in intervals)


def _enu_interpolant(t: np.ndarray, enu: np.ndarray, i: int) -> Callable[[float], float]:
    """Elevation [deg] at ``t[i] + tau`` from cubics through the ENU components around sample i.

    The station-to-satellite vector is nearly linear in time, so its cubic is accurate to
    centimetres over 30 s; the elevation itself is not smooth (a cusp at the zenith).
    """
    polys = [_local_poly(t, enu[:, axis], i)[0] for axis in range(3)]

    def elevation(tau: float) -> float:
        east, north, up = (_horner(p, tau) for p in polys)
        return math.degrees(math.atan2(up, math.hypot(east, north)))

    return elevation


def _peak(t: np.ndarray, enu: np.ndarray, el_deg: np.ndarray, j: int) -> tuple[float, float]:
    """The culmination near the highest sample ``j``: its time [s] and elevation [deg]."""
    from scipy.optimize import minimize_scalar

    best, when = float(el_deg[j]), float(t[j])
    for i in (j - 1, j):  # the peak lies in one of the two steps beside sample j
        if 0 <= i < len(t) - 1:
            elev = _enu_interpolant(t, enu, i)
            res = minimize_scalar(lambda tau, f=elev: -f(tau), bounds=(0.0, t[i + 1] - t[i]), method="bounded", options={"xatol": 1e-2})
            if -float(res.fun) > best:
                best, when = -float(res.fun), float(t[i] + res.x)
    return when, best


def _pass_spans(track: OrbitTrack, station_index: int, min_elevation_deg: float | None, eclipses=None):
    if not 0 <= station_index < track.elevation_deg.shape[0]:
        raise IndexError(f"station_index={station_index}: the track has {track.elevation_deg.shape[0]} stations")
    if min_elevation_deg is None:
        min_elevation_deg = track.min_elevation_deg[station_index]
    t, el, enu = track.t_s, track.elevation_deg[station_index], track.topocentric_m[station_index]

    def refine(i: int) -> float:
        elev = _enu_interpolant(t, enu, i)
        return _root_in_bracket(lambda tau: elev(tau) - min_elevation_deg, t[i], t[i + 1])

    spans = _spans(t, el >= min_elevation_deg, refine)
    if eclipses is None:
        eclipses = eclipse_intervals(track, 0.5)
    out = []
    for span in spans:
        k = np.flatnonzero((t >= span.start_s) & (t <= span.end_s))
        j = int(k[np.argmax(el[k])])
        when, peak = _peak(t, enu, el, j)
        dark = _overlap_s((span.start_s, span.end_s), eclipses) >= 0.5 * (span.end_s - span.start_s)
        out.append((Pass(span.start_s, span.end_s, peak, bool(dark), station_index, when), span))
    return out


def passes(track: OrbitTrack, station_index: int = 0, min_elevation_deg: float | None = None) -> list[Pass]:
    """The passes of the satellite above ``min_elevation_deg`` at one station, in time order.

    Args:
        track: the track (its ``elevation_deg`` row ``station_index``).
        station_index: which station.
        min_elevation_deg: the elevation mask [deg]; default the station's own.

    Rise, set and culmination are refined between samples by cubic interpolation of the
    station-to-satellite vector; passes are clipped at the track's ends.
    """
    return [p for p, _ in _pass_spans(track, station_index, min_elevation_deg)]


def events(track: OrbitTrack, stations: Sequence[StationConfig] | None = None) -> list[OrbitEvent]:
    """The eclipse and pass crossings on the track as time-sorted :class:`OrbitEvent` records.

    Only real crossings are listed: an eclipse or pass already under way at the start of the
    track (read ``track.sunlit_fraction[0]`` and ``track.elevation_deg[:, 0]`` for the initial
    state) or still running at its end gives no event there, so consecutive chunks from
    :func:`iter_tracks` concatenate without duplicates.

    Args:
        track: the track.
        stations: the stations of the track (for their minimum elevations and names); default
            the ones recorded in the track.
    """
    if stations is not None and len(stations) != track.elevation_deg.shape[0]:
        raise ValueError(f"{len(stations)} stations given, but the track has {track.elevation_deg.shape[0]}")
    out: list[OrbitEvent] = []
    eclipse_spans = _eclipse_spans(track, 0.5)
    eclipses = [(s.start_s, s.end_s) for s in eclipse_spans]
    for s in eclipse_spans:
        if not s.start_clipped:
            out.append(OrbitEvent(s.start_s, "eclipse_start", ""))
        if not s.end_clipped:
            out.append(OrbitEvent(s.end_s, "eclipse_end", ""))
    for k in range(track.elevation_deg.shape[0]):
        name = stations[k].name if stations is not None else track.station_names[k]
        mask = stations[k].min_elevation_deg if stations is not None else None
        for _, s in _pass_spans(track, k, mask, eclipses):
            if not s.start_clipped:
                out.append(OrbitEvent(s.start_s, "pass_start", name))
            if not s.end_clipped:
                out.append(OrbitEvent(s.end_s, "pass_end", name))
    out.sort(key=lambda e: (e.t_s, e.kind, e.detail))
    return out
