"""Thermal physics of the satellite: a lumped RC network (structure -> bench -> oven), the
oven's PI heater, the orbital heat loads (albedo and Earth IR by geometry), and the bench's
thermal expansion that moves the input fibre.

Pure models: floats and numpy arrays in, no simulation framework.
"""

from .heater import OvenHeater, heater_limit_W
from .earth_loads import albedo_view_factor, nadir_view_factor
from .loads import EnvironmentLoads, structure_load_W
from .network import NODES, ThermalNetwork, ThermalState, fibre_offset_um, heat_balance_W
from .params import (
    STEFAN_BOLTZMANN_W_PER_M2_K4,
    BenchConfig,
    EnvironmentConfig,
    InitialTemperaturesConfig,
    OvenConfig,
    StructureConfig,
    ThermalConfig,
)

__all__ = [
    "NODES",
    "STEFAN_BOLTZMANN_W_PER_M2_K4",
    "BenchConfig",
    "EnvironmentLoads",
    "EnvironmentConfig",
    "InitialTemperaturesConfig",
    "OvenConfig",
    "OvenHeater",
    "StructureConfig",
    "ThermalConfig",
    "ThermalNetwork",
    "ThermalState",
    "albedo_view_factor",
    "fibre_offset_um",
    "heat_balance_W",
    "heater_limit_W",
    "nadir_view_factor",
    "structure_load_W",
]
