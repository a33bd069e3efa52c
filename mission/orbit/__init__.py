"""Orbit physics: SGP4 track, Sun ephemeris, Earth shadow with penumbra, ground passes.

Pure numpy/scipy/skyfield/sgp4: nothing here imports SimPy; the engine turns
:func:`events` into SimPy events.
"""

from __future__ import annotations

from .._lazy import lazy_exports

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
    "critical_beta_deg": "geometry",
    "cylindrical_eclipse_fraction": "geometry",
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
    "track_at_times": "track",
}

__getattr__, __all__ = lazy_exports(__name__, _EXPORTS)
