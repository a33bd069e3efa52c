"""Orbit physics: SGP4 track, Sun ephemeris, Earth shadow with penumbra, ground passes.

Pure numpy/scipy/skyfield/sgp4: nothing here imports SimPy; the engine turns
:func:`events` into SimPy events.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the names as mypy and editors see them (typed); at run time each loads on first use
    from .config import MICIUS_STATIONS as MICIUS_STATIONS
    from .config import OrbitConfig as OrbitConfig
    from .config import StationConfig as StationConfig
    from .ephemeris import load_ephemeris as load_ephemeris
    from .ephemeris import load_timescale as load_timescale
    from .ephemeris import satellite_from_config as satellite_from_config
    from .ephemeris import start_time as start_time
    from .ephemeris import sun_ra_dec_deg as sun_ra_dec_deg
    from .geometry import beta_angle_deg as beta_angle_deg
    from .geometry import raan_for_beta_deg as raan_for_beta_deg
    from .geometry import sunlit_fraction as sunlit_fraction
    from .track import OrbitEvent as OrbitEvent
    from .track import OrbitTrack as OrbitTrack
    from .track import Pass as Pass
    from .track import compute_track as compute_track
    from .track import eclipse_intervals as eclipse_intervals
    from .track import events as events
    from .track import iter_tracks as iter_tracks
    from .track import passes as passes
    from .track import penumbra_intervals as penumbra_intervals

#: Public names and the submodule each lives in, imported on first use so that importing
#: the package (e.g. for its config) stays cheap.
_EXPORTS = {
    "MICIUS_STATIONS": "config",
    "OrbitConfig": "config",
    "OrbitEvent": "track",
    "OrbitTrack": "track",
    "Pass": "track",
    "StationConfig": "config",
    "beta_angle_deg": "geometry",
    "compute_track": "track",
    "eclipse_intervals": "track",
    "events": "track",
    "iter_tracks": "track",
    "load_ephemeris": "ephemeris",
    "load_timescale": "ephemeris",
    "passes": "track",
    "penumbra_intervals": "track",
    "raan_for_beta_deg": "geometry",
    "satellite_from_config": "ephemeris",
    "start_time": "ephemeris",
    "sun_ra_dec_deg": "ephemeris",
    "sunlit_fraction": "geometry",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS, globals())
