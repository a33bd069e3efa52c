"""Thermal scenario sections: the lumped nodes, the orbital environment and the oven heater.

The defaults describe a ~100-kg-class LEO science satellite (~500 km, sun-synchronous, the
Micius orbit) carrying a PPLN crystal in a small copper oven on an optical bench. Where each
number comes from is listed in ``design/thermal_network.md``; the short form is in each
field's ``doc``.

Every temperature in a scenario is in degrees Celsius (``_C``); the network works in kelvin.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..constants import ZERO_CELSIUS_K
from ..errors import ScenarioError
from ..schema import spec

__all__ = [
    "StructureConfig",
    "BenchNodeConfig",
    "OvenConfig",
    "EnvironmentConfig",
    "InitialTemperaturesConfig",
    "ThermalConfig",
]


_ABSOLUTE_ZERO_C = -ZERO_CELSIUS_K


@dataclass(frozen=True)
class StructureConfig:
    """The spacecraft body and its radiator: the only node that sees space.

    It absorbs sunlight on ``sun_facing_area_m2``, Earth albedo and Earth IR on
    ``earth_facing_area_m2``, carries the platform's internal dissipation, and radiates from
    ``area_m2`` to deep space.
    """

    area_m2: float = spec(
        1.25, doc="exterior area that radiates to space (the rest is under MLI) [m^2]", gt=0)
    sun_facing_area_m2: float = spec(
        0.35, doc="orbit-mean area projected towards the sun, for solar absorption [m^2]", ge=0)
    earth_facing_area_m2: float = spec(
        0.5, doc="area facing nadir, for albedo and Earth IR [m^2]", ge=0)
    absorptivity: float = spec(
        0.5, doc="solar absorptivity of the exterior (area mix of cells, white paint, MLI)",
        ge=0, le=1)
    emissivity: float = spec(
        0.8, doc="hemispherical IR emissivity of the exterior (also its IR absorptivity)",
        gt=0, le=1)
    heat_capacity_J_per_K: float = spec(
        18000.0, doc="heat capacity of the shell: ~20 kg of aluminium at 900 J/(kg K) [J/K]",
        gt=0)
    dissipation_W: float = spec(
        60.0, doc="platform dissipation for a network run on its own [W]; a mission dissipates "
        "the power section's loads instead (power.base_load_W and the payload's share)", ge=0)


@dataclass(frozen=True)
class BenchNodeConfig:
    """The optical bench that carries the oven and the actuated input fibre."""

    heat_capacity_J_per_K: float = spec(
        4000.0, doc="heat capacity: ~4.5 kg aluminium breadboard and mounts [J/K]", gt=0)
    conductance_to_structure_W_per_K: float = spec(
        0.5, doc="conductance of the isolating (titanium flexure) mounts to the structure, "
        "0 for none [W/K]",
        ge=0)
    dissipation_W: float = spec(
        3.0, doc="share of power.payload_load_W dissipated on the bench: pump laser and detectors "
        "(the rest heats the structure; the stage drivers add power.alignment_power_W while "
        "aligning) [W]", ge=0)
    expansion_um_per_K: tuple[float, float, float] = spec(
        (0.4, 0.4, 1.2),
        doc="fibre-tip displacement per kelvin of bench temperature along x, y, z [um/K]")
    reference_C: float = spec(
        20.0, doc="bench temperature at which the fibre offset is zero (aligned) [degC]",
        gt=_ABSOLUTE_ZERO_C)


@dataclass(frozen=True)
class OvenConfig:
    """The crystal oven: a small copper block with a heater and a PI temperature controller."""

    heat_capacity_J_per_K: float = spec(
        30.0, doc="heat capacity: ~75 g of copper plus the 10 mm PPLN crystal [J/K]", gt=0)
    conductance_to_bench_W_per_K: float = spec(
        0.05, doc="conductance of the oven's insulating standoffs to the bench [W/K]", ge=0)
    setpoint_C: float = spec(
        28.0, doc="crystal set point; set it to the peak-brightness temperature that "
        "`python -m mission.source` reports [degC]", gt=_ABSOLUTE_ZERO_C, le=250)
    max_power_W: float = spec(3.0, doc="heater's maximum electrical power [W]", gt=0)
    proportional_gain_W_per_K: float = spec(
        2.0, doc="PI controller proportional gain [W/K]", ge=0)
    integral_gain_W_per_K_s: float = spec(
        0.03, doc="PI controller integral gain [W/(K s)]", ge=0)

    def validate(self, path: str) -> None:
        """Reject a controller that can never switch the heater on."""
        if self.proportional_gain_W_per_K == 0 and self.integral_gain_W_per_K_s == 0:
            where = f"{path}.proportional_gain_W_per_K" if path else "proportional_gain_W_per_K"
            raise ScenarioError(
                where, self.proportional_gain_W_per_K,
                "with integral_gain_W_per_K_s also 0 the heater never turns on; "
                "set either gain > 0 (defaults: 2.0 W/K and 0.03 W/(K s))")


@dataclass(frozen=True)
class EnvironmentConfig:
    """The orbital heat loads: direct sun, Earth albedo, Earth IR, and the deep-space sink."""

    solar_constant_W_per_m2: float = spec(
        1361.0, doc="total solar irradiance at 1 AU (Kopp & Lean 2011) [W/m^2]", gt=0)
    albedo_fraction: float = spec(
        0.30, doc="Earth's albedo, orbit mean (Gilmore 2002, ch. 2; shorter averages vary more)",
        ge=0, le=1)
    earth_ir_W_per_m2: float = spec(
        237.0, doc="Earth's outgoing long-wave radiation, global mean (Gilmore 2002, ch. 2) "
        "[W/m^2]", ge=0)
    earth_view_factor: float | None = spec(
        None, doc="view factor of the Earth-facing area to Earth; null = a nadir plate at the "
        "orbit's altitude, (R_E/(R_E+h))^2 (0.86 at 500 km, 0.81 at 700 km; Gilmore 2002, ch. 2)",
        ge=0, le=1)
    deep_space_K: float = spec(
        2.725, doc="sink temperature of deep space, the CMB (Fixsen 2009) [K]", ge=0)


@dataclass(frozen=True)
class InitialTemperaturesConfig:
    """Node temperatures at the start of the run (by default the orbit-mean state of the
    default ~500 km orbit: the last day of a 60-orbit leo run, design/earth_loads.md)."""

    structure_C: float = spec(2.0, doc="structure [degC]", gt=_ABSOLUTE_ZERO_C)
    bench_C: float = spec(9.8, doc="optical bench [degC]", gt=_ABSOLUTE_ZERO_C)
    oven_C: float = spec(28.0, doc="crystal oven [degC]", gt=_ABSOLUTE_ZERO_C)


@dataclass(frozen=True)
class ThermalConfig:
    """The lumped thermal network: structure -> optical bench -> crystal oven."""

    structure: StructureConfig = spec(doc="spacecraft body and radiator", factory=StructureConfig)
    bench: BenchNodeConfig = spec(doc="optical bench and fibre mount", factory=BenchNodeConfig)
    oven: OvenConfig = spec(doc="crystal oven and its heater controller", factory=OvenConfig)
    environment: EnvironmentConfig = spec(
        doc="orbital heat loads", factory=EnvironmentConfig)
    initial: InitialTemperaturesConfig = spec(
        doc="initial node temperatures", factory=InitialTemperaturesConfig)
