"""The ground track: the sub-satellite point over the run, the stations and their visibility circles.

The sub-satellite point is the geodetic latitude and longitude (WGS84) of the run's own orbit
samples (:attr:`~mission.engine.orbitdata.OrbitData.fixed_position_m`, the SGP4 position in the
Earth-fixed frame every ``mission.step_s``, converted by
:func:`~mission.orbit.geometry.geodetic_from_fixed`): the report propagates nothing. A station's visibility circle is the set of sub-satellite
points from which the satellite stands above the station's minimum elevation ε at altitude
h: Earth central angle ψ = arccos(R cos ε / (R + h)) − ε (spherical Earth; e.g. Wertz &
Larson, *Space Mission Analysis and Design*, 3rd ed., Eq. 5-17 with 5-18), drawn as a small
circle of that angular radius. No coastlines: the project ships no map data.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..constants import EARTH_RADIUS_M, SECONDS_PER_DAY
from .files import save_figure
from .timeline import station_color

if TYPE_CHECKING:
    from ..engine.orbitdata import OrbitData
    from ..scenario import Scenario

__all__ = ["subsatellite_points", "visibility_radius_deg", "small_circle", "plot_ground_track"]


def subsatellite_points(orbit: OrbitData, span_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The orbit's samples over ``[0, span_s]``: times [s], geodetic latitude, longitude [deg] and height [m]."""
    from ..orbit.geometry import geodetic_from_fixed

    if orbit.fixed_position_m is None:
        raise ValueError("the orbit holds no Earth-fixed positions (an OrbitData built without fixed_position_m)")
    n = int(np.searchsorted(orbit.t_s, span_s, side="right"))
    lat, lon, height = geodetic_from_fixed(orbit.fixed_position_m[:n])
    return orbit.t_s[:n], lat, lon, height


def visibility_radius_deg(altitude_m: float, min_elevation_deg: float) -> float:
    """Earth central angle from a station to the edge of its visibility at ``min_elevation_deg`` [deg]."""
    eps = math.radians(min_elevation_deg)
    return math.degrees(math.acos(EARTH_RADIUS_M * math.cos(eps) / (EARTH_RADIUS_M + altitude_m)) - eps)


def small_circle(lat_deg: float, lon_deg: float, radius_deg: float, n: int = 181) -> tuple[np.ndarray, np.ndarray]:
    """Points at angular distance ``radius_deg`` around (lat, lon) on a sphere (the destination-point formula)."""
    p1, l1, d = math.radians(lat_deg), math.radians(lon_deg), math.radians(radius_deg)
    brg = np.linspace(0, 2 * np.pi, n)
    p2 = np.arcsin(np.sin(p1) * np.cos(d) + np.cos(p1) * np.sin(d) * np.cos(brg))
    l2 = l1 + np.arctan2(np.sin(brg) * np.sin(d) * np.cos(p1), np.cos(d) - np.sin(p1) * np.sin(p2))
    return np.degrees(p2), (np.degrees(l2) + 180.0) % 360.0 - 180.0


def _break_wraps(lon: np.ndarray, *ys: np.ndarray):
    """Insert NaN where the longitude jumps across ±180° so that lines do not streak across the map."""
    jumps = np.flatnonzero(np.abs(np.diff(lon)) > 180.0) + 1
    return (np.insert(lon.astype(float), jumps, np.nan), *(np.insert(y.astype(float), jumps, np.nan) for y in ys))


def _in_intervals(t: np.ndarray, intervals) -> np.ndarray:
    mask = np.zeros(t.shape, bool)
    if not len(t):
        return mask
    lo, hi = float(t[0]), float(t[-1])
    for a, b in intervals:
        if b >= lo and a <= hi:  # only the intervals the drawn span meets (a year has thousands)
            mask |= (t >= a) & (t <= b)
    return mask


def plot_ground_track(scenario: Scenario, orbit: OrbitData, duration_s: float, out: Path, max_span_s: float = SECONDS_PER_DAY) -> tuple[Path, str]:
    """Draw the track (first ``max_span_s`` of the run, at the orbit's samples), eclipses dashed, passes bold per station.

    Returns:
        The PNG's path and a caption that says what it shows.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    span = min(duration_s, max_span_s)
    t, lat, lon, height = subsatellite_points(orbit, span)
    fig, ax = plt.subplots(figsize=(11, 5.6))
    dark = _in_intervals(t, orbit.eclipses)
    sun_lon, sun_lat = _break_wraps(lon, np.where(dark, np.nan, lat))
    ax.plot(sun_lon, sun_lat, color="#d9a400", lw=1.0, label="sunlit")
    ecl_lon, ecl_lat = _break_wraps(lon, np.where(dark, lat, np.nan))
    ax.plot(ecl_lon, ecl_lat, color="#334", lw=1.0, ls="--", label="in eclipse")
    names = [s.name for s in scenario.stations]
    for k, st in enumerate(scenario.stations):
        color = station_color(k)
        mine = [(p.start_s, p.end_s) for p in orbit.passes if p.station_index == k and p.start_s <= span]
        m = _in_intervals(t, mine)
        if m.any():
            pl, pa = _break_wraps(lon, np.where(m, lat, np.nan))
            ax.plot(pl, pa, color=color, lw=3.2, solid_capstyle="round")
        r = visibility_radius_deg(float(np.mean(height)), st.min_elevation_deg)
        clat, clon = small_circle(st.latitude_deg, st.longitude_deg, r)
        cl, ca = _break_wraps(clon, clat)
        ax.plot(cl, ca, color=color, lw=0.8, alpha=0.8)
        ax.plot(
            st.longitude_deg,
            st.latitude_deg,
            marker="^",
            color=color,
            ms=8,
            ls="none",
            label=f"{st.name} ({len(mine)} pass{'es' if len(mine) != 1 else ''}, ε ≥ {st.min_elevation_deg:g}°)",
        )
    ax.plot(lon[0], lat[0], "o", color="k", ms=5, label="start")
    ax.set(
        xlim=(-180, 180),
        ylim=(-90, 90),
        xlabel="longitude [°E]",
        ylabel="geodetic latitude [°N]",
        xticks=range(-180, 181, 30),
        yticks=range(-90, 91, 30),
        aspect="equal",
    )
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8.5, frameon=False)
    hours = span / 3600
    ax.set_title(f"Ground track, first {hours:.3g} h of the run")
    fig.tight_layout()
    path = save_figure(out, fig)
    shown = "the whole run" if span >= duration_s else f"the first {hours:.3g} h of a {duration_s / 86400:.3g}-day run"
    caption = (
        f"Ground track over {shown}: the sub-satellite point (WGS84), solid in sunlight and dashed in "
        f"eclipse; bold where a station sees the satellite (a pass), in that station's colour. Triangles: the "
        f"stations ({', '.join(names) or 'none'}); thin circles: where the satellite must be, at its mean "
        f"altitude of {np.mean(height) / 1e3:.0f} km, to stand above the station's minimum elevation."
    )
    return path, caption
