"""Thermal physics of the satellite: a lumped RC network (structure -> bench -> oven), the
oven's PI heater, the orbital heat loads (albedo and Earth IR by geometry), and the bench's
thermal expansion that moves the input fibre.

Pure models: floats and numpy arrays in, no simulation framework.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the names as mypy and editors see them (typed); at run time each loads on first use
    from .config import BenchNodeConfig as BenchNodeConfig
    from .config import EnvironmentConfig as EnvironmentConfig
    from .config import InitialTemperaturesConfig as InitialTemperaturesConfig
    from .config import OvenConfig as OvenConfig
    from .config import StructureConfig as StructureConfig
    from .config import ThermalConfig as ThermalConfig
    from .earth_loads import albedo_view_factor as albedo_view_factor
    from .earth_loads import nadir_view_factor as nadir_view_factor
    from .heater import OvenHeater as OvenHeater
    from .heater import heater_limit_W as heater_limit_W
    from .loads import EnvironmentLoads as EnvironmentLoads
    from .network import NODES as NODES
    from .network import ThermalNetwork as ThermalNetwork
    from .network import ThermalState as ThermalState
    from .network import fibre_offset_um as fibre_offset_um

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
    "heater_limit_W": "heater",
    "nadir_view_factor": "earth_loads",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS, globals())
