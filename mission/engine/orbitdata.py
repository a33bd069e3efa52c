"""The orbit reduced to what the mission needs: sunlit fraction, passes and events on a grid.

Computed once per (scenario, span) and shared by every controller's run of the same mission:
the orbit does not depend on the controller.
"""

from __future__ import annotations

import bisect
import dataclasses
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..constants import EARTH_MEAN_RADIUS_M
from ..orbit.attitude import body_axes, nadir_in_body, sun_distance_factor, sun_in_body
from ..orbit.track import OrbitEvent, Pass, _eclipse_spans, _pass_spans, iter_tracks
from ..thermal.earth_loads import albedo_view_factor, nadir_view_factor

__all__ = ["OrbitData", "orbit_data"]


@dataclass(frozen=True, eq=False)
class OrbitData:
    """The mission's view of the orbit.

    Attributes:
        t_s: sample times from the start [s] (uniform, ``step_s`` apart).
        sunlit_fraction: visible fraction of the solar disc at each sample.
        beta_deg: beta angle at each sample [deg].
        passes: every ground pass, time-sorted (all stations).
        eclipses: eclipse intervals ``(start_s, end_s)`` (half-penumbra threshold).
        events: eclipse and pass crossings, time-sorted.
        period_s: orbital period [s].
        in_pass_at_start: whether a pass is under way at ``t = 0``.
        albedo_view_factor: albedo view factor of a nadir plate (the visible sunlit cap) at
            each sample (:func:`mission.thermal.earth_loads.albedo_view_factor`).
        earth_view_factor: view factor of a nadir plate to Earth at each sample.
        sun_body: unit vector to the Sun in the body frame of ``orbit.attitude`` at each sample,
            (N, 3) (:mod:`mission.orbit.attitude`): the array's cosine and the faces' sunlit areas.
        nadir_body: unit vector to the Earth's centre in the body frame, (N, 3): the faces' view
            factors to the Earth.
        sun_distance_factor: ``(1 AU / r)^2`` at each sample, r the Sun's distance from the satellite.
        fixed_position_m: the satellite's Earth-fixed (ITRS) position at each sample, (N, 3) [m]: the
            reports' ground track and CZML read it (they propagate nothing).
        source: what this orbit was computed from, as text (the orbit and station sections, the span,
            the step, the ephemeris and the code's digest; set by :func:`orbit_data`, None for an orbit
            built otherwise): the key of the orbit-only outputs a report keeps in the disk cache.
    """

    t_s: np.ndarray
    sunlit_fraction: np.ndarray
    beta_deg: np.ndarray
    passes: tuple[Pass, ...]
    eclipses: tuple[tuple[float, float], ...]
    events: tuple[OrbitEvent, ...]
    period_s: float
    step_s: float
    albedo_view_factor: np.ndarray | None = None
    earth_view_factor: np.ndarray | None = None
    sun_body: np.ndarray | None = None
    nadir_body: np.ndarray | None = None
    sun_distance_factor: np.ndarray | None = None
    fixed_position_m: np.ndarray | None = None
    source: str | None = None

    def fixed_position_at(self, t_s: np.ndarray) -> np.ndarray:
        """The Earth-fixed (ITRS) position at any times of the run, (N, 3) [m], from the samples alone.

        Lagrange interpolation through the :data:`LAGRANGE_POINTS` samples around each time (degree
        5; on LEO's 30 s grid ~5e-5 m from SGP4 itself, ``tests/engine/test_orbit_record.py``): the
        link and key read the satellite where the run's own record has it, and propagate nothing.
        """
        if self.fixed_position_m is None:
            raise ValueError("the orbit holds no Earth-fixed positions (an OrbitData built without fixed_position_m)")
        t = np.asarray(t_s, dtype=float)
        nodes_t, xyz = self.t_s, self.fixed_position_m
        k = min(LAGRANGE_POINTS, len(nodes_t))
        first = np.clip(np.searchsorted(nodes_t, t, side="right") - k // 2, 0, len(nodes_t) - k)
        idx = first[:, None] + np.arange(k)  # (N, k): the stencil of each time
        tn = nodes_t[idx]
        weights = np.ones_like(tn)
        for j in range(k):
            for m in range(k):
                if m != j:
                    weights[:, j] *= (t - tn[:, m]) / (tn[:, j] - tn[:, m])
        return np.einsum("nk,nkd->nd", weights, xyz[idx])

    def index(self, t_s: float) -> int:
        """The sample at or just before ``t_s``."""
        return min(int(t_s / self.step_s + 1e-9), len(self.t_s) - 1)

    def in_pass(self, t_s: float) -> bool:
        """Whether some station sees the satellite at ``t_s``."""
        starts = self.__dict__.get("_starts_list")
        if starts is None:
            starts = [p.start_s for p in self.passes]
            object.__setattr__(self, "_starts_list", starts)
        i = bisect.bisect_right(starts, t_s)  # the passes that started by t_s; the last three may still run
        for p in self.passes[max(0, i - 3) : i]:
            if p.start_s <= t_s < p.end_s:
                return True
        return False

    def pass_overlap_s(self, t0_s: float, t1_s: float) -> float:
        """Time within ``[t0_s, t1_s)`` that some station sees the satellite [s] (overlapping passes once)."""
        starts = self.__dict__.get("_starts_list")
        if starts is None:
            self.in_pass(t0_s)  # builds the sorted start list
            starts = self.__dict__["_starts_list"]
        i = bisect.bisect_right(starts, t1_s)
        spans = sorted((max(p.start_s, t0_s), min(p.end_s, t1_s)) for p in self.passes[max(0, i - 4) : i] if p.end_s > t0_s and p.start_s < t1_s)
        total, edge = 0.0, t0_s
        for a, b in spans:  # the union of the passes inside the interval
            a = max(a, edge)
            if b > a:
                total += b - a
                edge = b
        return total

    def next_pass_start(self, t_s: float) -> float:
        """Start of the next pass after ``t_s`` [s] (inf if none)."""
        starts = self._starts
        i = int(np.searchsorted(starts, t_s, side="right"))
        return float(starts[i]) if i < len(starts) else float("inf")

    def _near(self, t_s: float):
        starts = self._starts
        i = int(np.searchsorted(starts, t_s, side="right"))
        return self.passes[max(0, i - 3) : i]

    @property
    def _starts(self) -> np.ndarray:
        cached = self.__dict__.get("_starts_cache")
        if cached is None:
            cached = np.array([p.start_s for p in self.passes])
            object.__setattr__(self, "_starts_cache", cached)
        return cached


#: Samples per interpolation stencil of :meth:`OrbitData.fixed_position_at` (a degree-5 polynomial).
LAGRANGE_POINTS = 6

#: Below this altitude an orbit has re-entered (or SGP4 has left its domain): the mission cannot fly it.
MIN_ALTITUDE_KM = 100.0


def _check_propagation(radius_m: np.ndarray, t_s: np.ndarray, orbit_cfg) -> None:
    """Refuse a mission whose orbit SGP4 cannot propagate to its end (NaN positions, error codes) or that
    decays below :data:`MIN_ALTITUDE_KM` before it (only ``t = 0`` is checked when the scenario is read)."""
    from ..errors import ScenarioError

    where = "orbit.tle_line2" if orbit_cfg.uses_tle else "orbit.altitude_km"
    value = orbit_cfg.tle_line2 if orbit_cfg.uses_tle else orbit_cfg.altitude_km
    bad = ~np.isfinite(radius_m) | (radius_m < EARTH_MEAN_RADIUS_M + 1e3 * MIN_ALTITUDE_KM)
    if np.any(bad):
        when = float(t_s[np.argmax(bad)]) / 86400.0
        raise ScenarioError(
            where,
            value,
            f"SGP4 cannot carry the orbit through the mission: it fails or falls below "
            f"{MIN_ALTITUDE_KM:g} km after {when:.2f} days; shorten --orbits or use a higher orbit",
        )


#: The modules whose code computes an orbit (their source is part of its cache key, :mod:`mission.cache`).
_ORBIT_CODE = (
    "mission.engine.orbitdata",
    "mission.orbit.track",
    "mission.orbit.attitude",
    "mission.orbit.geometry",
    "mission.orbit.ephemeris",
    "mission.orbit.elements",
    "mission.orbit.config",
    "mission.thermal.earth_loads",
    "mission.constants",
)
#: The fields that are not arrays (every other field is a numpy array, or None): how the cache stores them.
_RECORDS = ("passes", "eclipses", "events", "period_s", "step_s", "source")


def orbit_data(orbit_cfg, stations, duration_s: float, step_s: float) -> OrbitData:
    """Propagate the orbit over ``[0, duration_s]`` in day-long chunks and keep the essentials.

    The result is kept in the disk cache (:mod:`mission.cache`), keyed by the orbit and station
    sections, the span, the step, the ephemeris file and the code that computes it: the same
    scenario's next run reads it back to the bit instead of propagating again.
    """
    from ..cache import cached_arrays, code_digest
    from ..orbit.ephemeris import ephemeris_path

    eph = ephemeris_path()
    inputs = repr((orbit_cfg, tuple(stations), float(duration_s), float(step_s), eph, os.path.getsize(eph)))
    orbit = _from_arrays(cached_arrays("orbit", inputs, _ORBIT_CODE, lambda: _to_arrays(_propagate(orbit_cfg, stations, duration_s, step_s))))
    return dataclasses.replace(orbit, source=f"{inputs} {code_digest(_ORBIT_CODE)}")


def _to_arrays(o: OrbitData) -> dict[str, np.ndarray]:
    """An :class:`OrbitData` as numpy arrays (for the cache; :func:`_from_arrays` is its inverse, to the bit)."""
    out = {f.name: getattr(o, f.name) for f in dataclasses.fields(o) if f.name not in _RECORDS and getattr(o, f.name) is not None}
    out["passes"] = np.array([tuple(float(v) for v in p) for p in o.passes], dtype=float).reshape(-1, len(Pass._fields))
    out["eclipses"] = np.array(o.eclipses, dtype=float).reshape(-1, 2)
    out["event_t_s"] = np.array([e.t_s for e in o.events], dtype=float)
    out["event_kind"] = np.array([e.kind for e in o.events], dtype=str)
    out["event_detail"] = np.array([e.detail for e in o.events], dtype=str)
    out["period_step_s"] = np.array([o.period_s, o.step_s], dtype=float)
    return out


def _from_arrays(a: dict[str, np.ndarray]) -> OrbitData:
    types = [type(v) for v in Pass(0.0, 0.0, 0.0, False)]  # each field's type (bool and int fields back as such)
    passes = tuple(Pass._make(t(v) for t, v in zip(types, row, strict=True)) for row in a["passes"].tolist())
    events = tuple(OrbitEvent(t, str(k), str(d)) for t, k, d in zip(a["event_t_s"].tolist(), a["event_kind"].tolist(), a["event_detail"].tolist(), strict=True))
    eclipses = tuple((s, e) for s, e in a["eclipses"].tolist())
    period, step = a["period_step_s"].tolist()
    arrays: dict[str, Any] = {f.name: a.get(f.name) for f in dataclasses.fields(OrbitData) if f.name not in _RECORDS}
    return OrbitData(passes=passes, eclipses=eclipses, events=events, period_s=period, step_s=step, **arrays)


def _propagate(orbit_cfg, stations, duration_s: float, step_s: float) -> OrbitData:
    """:func:`orbit_data` without the cache."""
    t, sun, beta, all_passes, ecl, evs, alb, vf = [], [], [], [], [], [], [], []
    sun_body, nadir_body, dist, fixed = [], [], [], []
    attitude = getattr(orbit_cfg, "attitude", "nadir")
    period = float("nan")
    for k, track in enumerate(iter_tracks(orbit_cfg, stations, duration_s, step_s)):
        sl = slice(0 if k == 0 else 1, None)  # neighbouring chunks share their boundary sample
        t.append(track.t_s[sl])
        sun.append(track.sunlit_fraction[sl])
        beta.append(track.beta_deg[sl])
        radius_m = np.linalg.norm(track.position_m[sl], axis=-1)
        _check_propagation(radius_m, track.t_s[sl], orbit_cfg)
        alb.append(albedo_view_factor(track.position_m[sl], track.sun_position_m[sl]))
        vf.append(nadir_view_factor(radius_m - EARTH_MEAN_RADIUS_M))
        r, v, s_m = track.position_m[sl], track.velocity_m_s[sl], track.sun_position_m[sl]
        axes = body_axes(r, v, s_m, attitude)
        sun_body.append(sun_in_body(axes, r, s_m))
        nadir_body.append(nadir_in_body(axes, r))
        dist.append(sun_distance_factor(r, s_m))
        if track.fixed_position_m is not None:
            fixed.append(track.fixed_position_m[sl])
        period = track.period_s
        chunk_passes, chunk_ecl, chunk_evs = _crossings(track, stations)
        all_passes.extend(chunk_passes)
        ecl.extend(chunk_ecl)
        evs.extend(chunk_evs)
    all_passes = _merge_chunks(sorted(all_passes, key=lambda p: p.start_s))
    return OrbitData(
        np.concatenate(t),
        np.concatenate(sun),
        np.concatenate(beta),
        tuple(all_passes),
        tuple(_merge_intervals(sorted(ecl))),
        tuple(sorted(evs)),
        period,
        step_s,
        albedo_view_factor=np.concatenate(alb),
        earth_view_factor=np.concatenate(vf),
        sun_body=np.concatenate(sun_body),
        nadir_body=np.concatenate(nadir_body),
        sun_distance_factor=np.concatenate(dist),
        fixed_position_m=np.concatenate(fixed) if fixed else None,
    )


def _crossings(track, stations) -> tuple[list[Pass], list[tuple[float, float]], list[OrbitEvent]]:
    """A chunk's passes, eclipse intervals and events, each crossing refined once.

    The same records as ``passes(track, j)`` for every station, ``eclipse_intervals(track)``
    and ``events(track, stations)``. Those refine the eclipse crossings once per station and
    every pass twice (rise, set and culmination).
    """
    ecl_spans = _eclipse_spans(track, 0.5)
    eclipses = [(s.start_s, s.end_s) for s in ecl_spans]
    evs = []
    for s in ecl_spans:
        if not s.start_clipped:
            evs.append(OrbitEvent(s.start_s, "eclipse_start", ""))
        if not s.end_clipped:
            evs.append(OrbitEvent(s.end_s, "eclipse_end", ""))
    out: list[Pass] = []
    for k, station in enumerate(stations):
        spans = _pass_spans(track, k, None, eclipses)
        out.extend(p for p, _ in spans)
        if station.min_elevation_deg != track.min_elevation_deg[k]:  # events use the station's own mask
            spans = _pass_spans(track, k, station.min_elevation_deg, eclipses)
        for _, s in spans:
            if not s.start_clipped:
                evs.append(OrbitEvent(s.start_s, "pass_start", station.name))
            if not s.end_clipped:
                evs.append(OrbitEvent(s.end_s, "pass_end", station.name))
    return out, eclipses, evs


def _merge_chunks(ps: list[Pass]) -> list[Pass]:
    """Join passes split at a chunk boundary (same station, one ends where the other starts)."""
    out: list[Pass] = []
    for p in ps:
        prev = next((q for q in reversed(out[-4:]) if q.station_index == p.station_index), None)
        if prev is not None and abs(prev.end_s - p.start_s) < 1e-6:
            top = p if p.max_elevation_deg > prev.max_elevation_deg else prev  # the culmination is the higher half's
            out[out.index(prev)] = prev._replace(end_s=p.end_s, max_elevation_deg=top.max_elevation_deg, culmination_s=top.culmination_s)
        else:
            out.append(p)
    return out


def _merge_intervals(iv: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for a, b in iv:
        if out and abs(out[-1][1] - a) < 1e-6:
            out[-1] = (out[-1][0], b)
        else:
            out.append((a, b))
    return out
