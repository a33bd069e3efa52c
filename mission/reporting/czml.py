"""A CZML export of the run's orbit, eclipses and ground passes, for viewing in Cesium (optional ``czml`` extra).

``orbit.czml`` holds, on the run's UTC clock, over the first :data:`MAX_SPAN_S` (three days; the
whole run if shorter: a file one can watch, written in the same time for a day or a year):

* ``satellite``: the SGP4 position in the Earth-fixed frame (ITRS, Cesium's ``FIXED``) every
  ``step_s`` (60 s, ~95 samples an orbit), Lagrange-interpolated, with its path half an orbit
  ahead and behind: the run's own orbit samples
  (:attr:`~mission.engine.orbitdata.OrbitData.fixed_position_m`, every ``mission.step_s``; every
  k-th of them when ``step_s`` is k of those steps), so the export propagates nothing;
* ``eclipse``: a dark marker on the satellite, shown only while it is in the Earth's shadow
  (the eclipse intervals of the run, sunlit fraction < 0.5);
* one packet per station (a labelled point), and one per pass: the line of sight from the
  station to the satellite, shown from rise to set.

Drop the file on https://sandcastle.cesium.com (or any Cesium viewer) to watch the run. Written
with the ``czml3`` library (``pip install 'mission[czml]'``); without it,
:func:`write_czml` raises a one-line :class:`~mission.errors.MissionError`.
"""

from __future__ import annotations

from datetime import datetime, timedelta, timezone
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..errors import MissionError
from .files import write_text

if TYPE_CHECKING:
    from ..engine.orbitdata import OrbitData
    from ..scenario import Scenario

__all__ = ["czml_available", "fixed_positions_m", "write_czml", "MAX_SPAN_S"]

#: The span the CZML covers at most [s] (from the start): three days at 60 s is ~4 300 samples.
MAX_SPAN_S = 3 * SECONDS_PER_DAY


def czml_available() -> bool:
    """Whether the optional ``czml3`` library is installed."""
    try:
        import czml3  # noqa: F401
    except ImportError:
        return False
    return True


def fixed_positions_m(orbit: OrbitData, span_s: float, step_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The orbit's Earth-fixed (ITRS) samples over ``[0, span_s]``, about ``step_s`` apart (every k-th sample of
    the orbit's grid, the last one kept): times [s], shape (N,), and positions, shape (N, 3) [m]."""
    if orbit.fixed_position_m is None:
        raise ValueError("the orbit holds no Earth-fixed positions (an OrbitData built without fixed_position_m)")
    n = int(np.searchsorted(orbit.t_s, span_s, side="right"))
    stride = max(1, int(round(step_s / orbit.step_s)))
    idx = np.unique(np.append(np.arange(0, n, stride), n - 1))
    return orbit.t_s[idx], orbit.fixed_position_m[idx]


def _iso(start: datetime, t_s: float) -> str:
    return (start + timedelta(seconds=float(t_s))).astimezone(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def write_czml(out: Path, scenario: Scenario, orbit: OrbitData, duration_s: float, step_s: float = 60.0, max_span_s: float = MAX_SPAN_S) -> Path:
    """Write ``out`` (a ``.czml`` file) with the orbit, eclipses, stations and passes of ``[0, min(duration_s, max_span_s)]``."""
    try:
        from czml3 import Clock, Color, Document, Label, Packet, Point, Polyline, Position
        from czml3 import Path as CzPath
        from czml3.enums import InterpolationAlgorithms
        from czml3.properties import PositionList
        from czml3.types import TimeInterval, TimeIntervalCollection
    except ImportError:
        raise MissionError("the CZML export needs the czml3 library: pip install 'mission[czml]'") from None
    from .passes import start_datetime

    start = start_datetime(scenario)
    duration_s = min(duration_s, max_span_s)
    t, xyz = fixed_positions_m(orbit, duration_s, step_s)
    step = float(t[1] - t[0]) if len(t) > 1 else step_s
    samples = np.column_stack([t, xyz]).ravel().tolist()
    whole = TimeInterval(start=_iso(start, 0.0), end=_iso(start, duration_s))

    def during(spans) -> TimeIntervalCollection | None:
        values = [TimeInterval(start=_iso(start, a), end=_iso(start, min(b, duration_s))) for a, b in spans if a < duration_s]
        return TimeIntervalCollection(values=values) if values else None

    packets = [
        Packet(
            id="document",
            name=f"{scenario.name}: orbit, eclipses and passes",
            version="1.0",
            clock=Clock(interval=whole, currentTime=_iso(start, 0.0), multiplier=60.0),
        ),
        Packet(
            id="satellite",
            name="satellite",
            availability=whole,
            position=Position(
                epoch=_iso(start, 0.0),
                cartesian=samples,
                referenceFrame="FIXED",
                interpolationAlgorithm=InterpolationAlgorithms.LAGRANGE,
                interpolationDegree=5,
            ),
            point=Point(pixelSize=8.0, color=Color(rgba=[255, 200, 0, 255])),
            path=CzPath(leadTime=orbit.period_s / 2, trailTime=orbit.period_s / 2, width=1.5, resolution=step),
            label=Label(text="satellite", font="12pt sans-serif"),
        ),
    ]
    shadow = during(orbit.eclipses)
    if shadow is not None:
        packets.append(
            Packet(
                id="eclipse",
                name="satellite in eclipse",
                availability=shadow,
                position=Position(reference="satellite#position"),
                point=Point(pixelSize=12.0, color=Color(rgba=[40, 40, 90, 255])),
            )
        )
    for k, st in enumerate(scenario.stations):
        packets.append(
            Packet(
                id=f"station-{k}",
                name=st.name,
                position=Position(cartographicDegrees=[st.longitude_deg, st.latitude_deg, st.altitude_m]),
                point=Point(pixelSize=9.0, color=Color(rgba=[0, 160, 255, 255])),
                label=Label(text=st.name, font="12pt sans-serif"),
            )
        )
    for i, p in enumerate(q for q in orbit.passes if q.start_s < duration_s):
        name = scenario.stations[p.station_index].name if p.station_index < len(scenario.stations) else str(p.station_index)
        packets.append(
            Packet(
                id=f"pass-{i}",
                name=f"pass {i}: {name}, max elevation {p.max_elevation_deg:.1f}°",
                availability=TimeInterval(start=_iso(start, p.start_s), end=_iso(start, min(p.end_s, duration_s))),
                polyline=Polyline(positions=PositionList(references=[f"station-{p.station_index}#position", "satellite#position"]), width=2.0),
            )
        )
    return write_text(out, Document(packets=packets).dumps())
