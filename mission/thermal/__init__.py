"""Thermal physics of the satellite: a lumped RC network (structure -> bench -> oven), the
oven's PI heater, the orbital heat loads (albedo and Earth IR by geometry), and the bench's
thermal expansion that moves the input fibre.

Pure models: floats and numpy arrays in, no simulation framework.
"""

from __future__ import annotations

from .._lazy import lazy_exports

#: Public names and the submodule each lives in, imported on first use so that importing
#: the package (e.g. for its config) stays cheap.
_EXPORTS = {
    "BenchNodeConfig": "config",
    "EnvironmentConfig": "config",
    "EnvironmentLoads": "loads",
    "InitialTemperaturesConfig": "config",
    "NODES": "network",
    "OvenConfig": "config",
    "OvenHeater": "heater",
    "StructureConfig": "config",
    "ThermalConfig": "config",
    "ThermalNetwork": "network",
    "ThermalState": "network",
    "albedo_view_factor": "earth_loads",
    "fibre_offset_um": "network",
    "heat_balance_W": "network",
    "heater_limit_W": "heater",
    "nadir_view_factor": "earth_loads",
    "structure_load_W": "loads",
}

__getattr__, __all__ = lazy_exports(__name__, _EXPORTS)
