"""Thermal scenario sections: the lumped nodes, the orbital environment and the oven heater.

The defaults describe a ~100-kg-class LEO science satellite (~500 km, sun-synchronous, the
Micius orbit) carrying a PPLN crystal in a small copper oven on an optical bench. Where each
number comes from is listed in ``design/thermal_network.md``; the short form is in each
field's ``doc``.

Every temperature in a scenario is in degrees Celsius (``_C``); the network works in kelvin.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Literal

from ..constants import ZERO_CELSIUS_K
from ..errors import ScenarioError
from ..schema import spec
from .materials import specific_heat_J_per_kg_K

__all__ = [
    "StructureConfig",
    "BenchNodeConfig",
    "OvenConfig",
    "EnvironmentConfig",
    "InitialTemperaturesConfig",
    "ThermalConfig",
]


_ABSOLUTE_ZERO_C = -ZERO_CELSIUS_K


#: The materials a node may be made of (:mod:`mission.thermal.materials` gives c_p and its source).
Material = Literal["aluminium_6061", "aluminium_7075", "copper", "titanium_ti6al4v", "stainless_304", "lithium_niobate"]

#: View factor of a plate to the Earth at 500 km, normal along nadir and at 90 deg to it
#: (:func:`mission.orbit.attitude.plate_view_factor_to_sphere`, R = 6371 km): the fixed-attitude
#: equivalents that :attr:`StructureConfig.earth_facing_area_m2` uses.
_F_NADIR_500KM = 0.8597562
_F_SIDE_500KM = 0.2672875


def _heat_capacity(mass_kg: float, material: str) -> float:
    return mass_kg * specific_heat_J_per_kg_K(material)


@dataclass(frozen=True)
class StructureConfig:
    """The spacecraft body and its radiator: the only node that sees space.

    A box of ``size_m`` (body axes x, y, z; see ``mission/orbit/attitude.py``) whose faces
    are each ``radiator_fraction`` bare radiator (white paint and cells, ``absorptivity``,
    ``emissivity``) and the rest MLI. The bare area radiates to space, absorbs the Sun on
    the faces lit at each sample (projected towards the Sun by the attitude), and Earth IR
    and albedo through each face's view factor to the Earth. The default is a ~100-kg-class
    bus of 0.8 m: 70 kg of structure panels and the boxes on them, as aluminium 6061.
    """

    size_m: tuple[float, float, float] = spec((0.8, 0.8, 0.8), doc="edges of the bus along body x (~velocity), y (-orbit normal), z (nadir) [m]", gt=0)
    radiator_fraction: tuple[float, float, float, float, float, float] = spec(
        (0.33, 0.33, 0.33, 0.33, 0.33, 0.33),
        doc="share of each face that is bare radiator, faces +x, -x, +y, -y, +z (nadir), -z (zenith); the rest is under MLI (0.33 of a 0.8-m cube: 1.27 m^2)",
        ge=0,
        le=1,
    )
    absorptivity: float = spec(0.5, doc="solar absorptivity of the exterior (area mix of cells, white paint, MLI)", ge=0, le=1)
    emissivity: float = spec(0.8, doc="hemispherical IR emissivity of the exterior (also its IR absorptivity)", gt=0, le=1)
    mass_kg: float = spec(70.0, doc="mass of the structure node: panels, brackets and the boxes mounted on them [kg] (70 % of a 100-kg bus)", gt=0)
    material: Material = spec("aluminium_6061", doc="the node's material (c_p: mission/thermal/materials.py)")
    dissipation_W: float = spec(
        60.0,
        doc="platform dissipation for a network run on its own [W]; a mission dissipates "
        "the power section's loads instead (power.base_load_W and the payload's share)",
        ge=0,
    )

    @functools.cached_property
    def face_areas_m2(self) -> tuple[float, ...]:
        """Bare radiator area of each face, +x, -x, +y, -y, +z, -z [m^2]."""
        x, y, z = self.size_m
        full = (y * z, y * z, x * z, x * z, x * y, x * y)
        return tuple(a * f for a, f in zip(full, self.radiator_fraction))

    @functools.cached_property
    def area_m2(self) -> float:
        """Exterior area that radiates to space (the bare faces) [m^2]."""
        return float(sum(self.face_areas_m2))

    @functools.cached_property
    def heat_capacity_J_per_K(self) -> float:
        """``mass_kg`` x the material's specific heat [J/K]."""
        return _heat_capacity(self.mass_kg, self.material)

    @functools.cached_property
    def sun_facing_area_m2(self) -> float:
        """Orbit-mean projected area towards the Sun for a network run without geometry [m^2].

        Nadir-pointing with the Sun in the orbit plane (beta = 0) it turns through the x-z
        plane: the mean of ``sum A_i max(0, n_i . s)`` over the turn is ``(A_+x + A_-x + A_+z
        + A_-z) / pi``. A mission takes the projection at each sample instead.
        """
        a = self.face_areas_m2
        return (a[0] + a[1] + a[4] + a[5]) / math.pi

    @functools.cached_property
    def earth_facing_area_m2(self) -> float:
        """Nadir-plate equivalent of the faces' Earth view at 500 km, nadir-pointing [m^2].

        ``sum A_i F_i / F_nadir`` (the four side faces at 90 deg to nadir, the zenith face
        none). A mission takes each face's view factor at each sample instead.
        """
        a = self.face_areas_m2
        return a[4] + (a[0] + a[1] + a[2] + a[3]) * _F_SIDE_500KM / _F_NADIR_500KM


@dataclass(frozen=True)
class BenchNodeConfig:
    """The optical bench that carries the oven and the actuated input fibre."""

    mass_kg: float = spec(4.5, doc="mass of the breadboard and its mounts [kg]", gt=0)
    material: Material = spec("aluminium_6061", doc="the breadboard's material (c_p: mission/thermal/materials.py)")
    conductance_to_structure_W_per_K: float = spec(0.5, doc="conductance of the isolating (titanium flexure) mounts to the structure, 0 for none [W/K]", ge=0)
    dissipation_W: float = spec(
        3.0,
        doc="share of power.payload_load_W dissipated on the bench: pump laser and detectors "
        "(the rest heats the structure; the stage drivers add power.alignment_power_W while "
        "aligning) [W]",
        ge=0,
    )
    expansion_um_per_K: tuple[float, float, float] = spec((0.4, 0.4, 1.2), doc="fibre-tip displacement per kelvin of bench temperature along x, y, z [um/K]")
    reference_C: float = spec(20.0, doc="bench temperature at which the fibre offset is zero (aligned) [degC]", gt=_ABSOLUTE_ZERO_C)

    @functools.cached_property
    def heat_capacity_J_per_K(self) -> float:
        """``mass_kg`` x the material's specific heat [J/K]."""
        return _heat_capacity(self.mass_kg, self.material)


@dataclass(frozen=True)
class OvenConfig:
    """The crystal oven: a small copper block with a heater and a PI temperature controller."""

    mass_kg: float = spec(0.075, doc="mass of the oven block [kg] (the 10-mm PPLN crystal, ~0.1 g, adds < 0.1 J/K)", gt=0)
    material: Material = spec("copper", doc="the oven block's material (c_p: mission/thermal/materials.py)")
    conductance_to_bench_W_per_K: float = spec(0.05, doc="conductance of the oven's insulating standoffs to the bench [W/K]", ge=0)
    setpoint_C: float = spec(
        28.0, doc="crystal set point; set it to the peak-brightness temperature that `mission source` reports [degC]", gt=_ABSOLUTE_ZERO_C, le=250
    )
    max_power_W: float = spec(3.0, doc="heater's maximum electrical power [W]", gt=0)
    proportional_gain_W_per_K: float = spec(2.0, doc="PI controller proportional gain [W/K]", ge=0)
    integral_gain_W_per_K_s: float = spec(0.03, doc="PI controller integral gain [W/(K s)]", ge=0)

    @functools.cached_property
    def heat_capacity_J_per_K(self) -> float:
        """``mass_kg`` x the material's specific heat [J/K]."""
        return _heat_capacity(self.mass_kg, self.material)

    def validate(self, path: str) -> None:
        """Reject a controller that can never switch the heater on."""
        if self.proportional_gain_W_per_K == 0 and self.integral_gain_W_per_K_s == 0:
            where = f"{path}.proportional_gain_W_per_K" if path else "proportional_gain_W_per_K"
            raise ScenarioError(
                where,
                self.proportional_gain_W_per_K,
                "with integral_gain_W_per_K_s also 0 the heater never turns on; set either gain > 0 (defaults: 2.0 W/K and 0.03 W/(K s))",
            )


@dataclass(frozen=True)
class EnvironmentConfig:
    """The orbital heat loads: direct sun, Earth albedo, Earth IR, and the deep-space sink."""

    solar_constant_W_per_m2: float = spec(
        1361.0, doc="total solar irradiance at 1 AU (Kopp & Lean 2011) [W/m^2]; a mission scales it (and the albedo) by (1 AU / r)^2 from the ephemeris", gt=0
    )
    albedo_fraction: float = spec(0.30, doc="Earth's albedo, orbit mean (Gilmore 2002, ch. 2; shorter averages vary more)", ge=0, le=1)
    earth_ir_W_per_m2: float = spec(237.0, doc="Earth's outgoing long-wave radiation, global mean (Gilmore 2002, ch. 2) [W/m^2]", ge=0)
    earth_view_factor: float | None = spec(
        None,
        doc="view factor of the Earth-facing area to Earth; null = a nadir plate at the "
        "orbit's altitude, (R_E/(R_E+h))^2 (0.86 at 500 km, 0.81 at 700 km; Gilmore 2002, ch. 2)",
        ge=0,
        le=1,
    )
    deep_space_K: float = spec(
        2.725,
        doc="sink temperature of deep space, the CMB (Fixsen 2009) [K]; at most 300 K, an effective "
        "sink for a radiator that also sees a warm Earth (~255 K, Gilmore 2002, ch. 2); a hotter sink is not "
        "deep space",
        ge=0,
        le=300,
    )


#: The hottest start [degC]: the top of the crystal's Sellmeier fit (Gayer et al. 2008: 20-200 degC; commercial
#: PPLN ovens also stop at 200 degC), far above a spacecraft's component limits (Gilmore 2002, ch. 1).
_MAX_START_C = 200.0
_HOTTEST_START = "at most 200 degC, the top of the crystal's Sellmeier fit (Gayer et al. 2008) and far above any spacecraft part"


@dataclass(frozen=True)
class InitialTemperaturesConfig:
    """Node temperatures at the start of the run (by default the orbit-mean state of the
    default ~500 km orbit: the last day of a 60-orbit leo run, design/attitude_pointing.md)."""

    structure_C: float = spec(-7.9, doc=f"structure [degC]; {_HOTTEST_START}", gt=_ABSOLUTE_ZERO_C, le=_MAX_START_C)
    bench_C: float = spec(0.8, doc=f"optical bench [degC]; {_HOTTEST_START}", gt=_ABSOLUTE_ZERO_C, le=_MAX_START_C)
    oven_C: float = spec(28.0, doc=f"crystal oven [degC]; {_HOTTEST_START}", gt=_ABSOLUTE_ZERO_C, le=_MAX_START_C)


@dataclass(frozen=True)
class ThermalConfig:
    """The lumped thermal network: structure -> optical bench -> crystal oven."""

    structure: StructureConfig = spec(doc="spacecraft body and radiator", factory=StructureConfig)
    bench: BenchNodeConfig = spec(doc="optical bench and fibre mount", factory=BenchNodeConfig)
    oven: OvenConfig = spec(doc="crystal oven and its heater controller", factory=OvenConfig)
    environment: EnvironmentConfig = spec(doc="orbital heat loads", factory=EnvironmentConfig)
    initial: InitialTemperaturesConfig = spec(doc="initial node temperatures", factory=InitialTemperaturesConfig)
