"""Electrical power bookkeeping: the solar array, the battery and the loads.

Pure energy accounting, no circuit model: the array (deployed wings, outside the thermal
network: what it shunts stays on the wings as heat) delivers a power proportional to the
sunlit fraction, the loads draw their power, the array feeds the loads first, the surplus
charges the battery (through the charge efficiency, until it is full; the rest is shunted),
and a shortfall is drawn from the battery (through the discharge efficiency, until it is
empty; what it cannot cover is an energy deficit). Every step keeps a ledger that closes:

    generated = stored + served + charge loss + discharge loss + shunted.

What the bus receives, ``served + charge loss + discharge loss``, becomes heat in the thermal
network's nodes (:func:`node_dissipation_W`; the battery's losses heat the structure).

The defaults are a ~100-kg-class LEO smallsat: a 0.6-m^2 triple-junction array (~183 W in
sunlight) and a 200-Wh Li-ion battery, which a 65-W platform + payload discharges to
~80 % in a 35-min eclipse (20 % depth of discharge, the usual LEO design value for long cycle
life; Wertz & Larson, *Space Mission Analysis and Design*, 3rd ed. 1999, sec. 11.4).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .constants import SECONDS_PER_HOUR
from .errors import ScenarioError
from .schema import spec

__all__ = ["ArrayConfig", "PowerConfig", "EnergyLedger", "Battery", "solar_power_W", "load_W", "node_dissipation_W"]


@dataclass(frozen=True)
class ArrayConfig:
    """How the solar array points: the cosine of incidence comes from the Sun vector in the body frame.

    ``two_axis`` tracks the Sun (cos = 1); ``one_axis`` turns about the body's y axis, the
    orbit normal when nadir-pointing (cos = cos beta); ``fixed`` is body-mounted with
    ``normal_body`` (e.g. (0, 1, 0): the orbit normal on the Sun's side for beta < 0, the
    dawn-dusk choice). See ``mission/orbit/attitude.py`` for the body frame.
    """

    pointing: Literal["fixed", "one_axis", "two_axis"] = spec(
        "one_axis", doc="fixed (body-mounted), one_axis (drive about body y, the orbit normal) or two_axis"
    )
    normal_body: tuple[float, float, float] = spec(
        (0.0, 0.0, -1.0), doc="the array's outward normal in the body frame, for pointing: fixed (default -z, the zenith face)"
    )

    def validate(self, path: str) -> None:
        """Reject a zero normal."""
        if not any(abs(c) > 0 for c in self.normal_body):
            raise ScenarioError(
                f"{path}.normal_body" if path else "normal_body", list(self.normal_body), "give a non-zero vector in the body frame, e.g. [0, 1, 0] (+y)"
            )


@dataclass(frozen=True)
class PowerConfig:
    """The power system: solar array, battery and load budget.

    ``min_soc`` may be at or above ``initial_soc``: a run may start with a depleted battery
    (after a safe-mode period, say); the scheduler then grants no alignment window until the
    array has charged the battery above the floor. ``min_soc`` is a budget, not a physical
    limit: the platform load keeps drawing below it, down to an empty battery.
    """

    array_area_m2: float = spec(0.6, doc="solar-cell area of the array [m^2]", ge=0)
    array_efficiency: float = spec(0.28, doc="cell efficiency at AM0 (triple-junction GaAs, ~28-30 % BOL; Azur Space 3G30C datasheet)", ge=0, le=1)
    array_derating: float = spec(
        0.8, doc="packing x wiring, temperature and ageing losses (the cosine of incidence is computed from power.array and the attitude)", ge=0, le=1
    )
    array: ArrayConfig = spec(doc="the array's pointing", factory=ArrayConfig)
    solar_constant_W_per_m2: float = spec(
        1361.0, doc="total solar irradiance at 1 AU (Kopp & Lean 2011) [W/m^2]; scaled by (1 AU / r)^2 from the ephemeris", gt=0
    )
    capacity_Wh: float = spec(200.0, doc="battery energy capacity [Wh]", gt=0)
    initial_soc: float = spec(0.9, doc="state of charge at the start (fraction)", ge=0, le=1)
    min_soc: float = spec(0.3, doc="floor the scheduler keeps the battery above when it grants power (fraction)", ge=0, lt=1)
    charge_efficiency: float = spec(0.95, doc="fraction of the charging energy that is stored (Li-ion)", gt=0, le=1)
    discharge_efficiency: float = spec(0.95, doc="fraction of the energy drawn that reaches the loads (Li-ion)", gt=0, le=1)
    base_load_W: float = spec(50.0, doc="platform: computer, attitude control, radio receive [W]", ge=0)
    payload_load_W: float = spec(15.0, doc="source electronics: pump laser and driver, detectors, time tagger [W]", ge=0)
    heater_shed_soc: float = spec(0.15, doc="state of charge at or below which the power system sheds the oven heater (fraction)", ge=0, le=1)
    alignment_power_W: float = spec(10.0, doc="extra draw while aligning: stage actuators and their drivers [W]", ge=0)

    @property
    def array_power_sunlit_W(self) -> float:
        """Array output in full sunlight at normal incidence and 1 AU [W]."""
        return self.solar_constant_W_per_m2 * self.array_area_m2 * self.array_efficiency * self.array_derating


def solar_power_W(sunlit_fraction, cfg: PowerConfig, cosine=1.0, distance_factor=1.0):
    """Array output (scalar or array) [W]: ``P_1AU * f_sun * cos(incidence) * (1 AU / r)^2``.

    Args:
        sunlit_fraction: 0 in umbra, 1 in full sunlight, between in penumbra.
        cfg: the power section.
        cosine: cosine of the Sun's incidence on the array
            (:func:`mission.orbit.attitude.array_cosine`), 1 for a Sun-tracking array.
        distance_factor: ``(1 AU / r)^2`` (:func:`mission.orbit.attitude.sun_distance_factor`).
    """
    if isinstance(sunlit_fraction, float) and isinstance(cosine, float) and isinstance(distance_factor, float):
        # the engine's scalar fast path: no numpy per step
        s = 0.0 if sunlit_fraction < 0.0 else (1.0 if sunlit_fraction > 1.0 else sunlit_fraction)
        c = 0.0 if cosine < 0.0 else (1.0 if cosine > 1.0 else cosine)
        return cfg.array_power_sunlit_W * s * c * distance_factor
    f = np.clip(np.asarray(sunlit_fraction, dtype=float), 0.0, 1.0)
    out = cfg.array_power_sunlit_W * f * np.clip(np.asarray(cosine, dtype=float), 0.0, 1.0) * np.asarray(distance_factor, dtype=float)
    return float(out) if out.ndim == 0 else out


def load_W(cfg: PowerConfig, heater_W: float = 0.0, payload_on: bool = True, aligning: bool = False) -> float:
    """Total electrical load [W]: platform, payload if on, oven heater, alignment if running.

    Args:
        cfg: the power section.
        heater_W: the oven heater's power now [W].
        payload_on: whether the source electronics run.
        aligning: whether an alignment window is running.
    """
    return cfg.base_load_W + (cfg.payload_load_W if payload_on else 0.0) + heater_W + (cfg.alignment_power_W if aligning else 0.0)


def node_dissipation_W(cfg: PowerConfig, bench_payload_W: float, alignment_W: float = 0.0, payload_on: bool = True) -> tuple[float, float]:
    """Where the loads other than the oven heater become heat: ``(structure_W, bench_W)``.

    Every watt delivered ends as heat inside the spacecraft (no load here radiates or stores
    a significant share: the pump laser's 0.2 mW and the radio's few watts of RF are
    neglected). The platform and the payload electronics off the bench (laser driver, time
    tagger) heat the structure; the pump laser and detectors (``bench_payload_W``) and the
    stage drivers while aligning heat the bench. The heater heats the oven.

    Args:
        cfg: the power section.
        bench_payload_W: share of ``payload_load_W`` dissipated on the bench [W]
            (``thermal.bench.dissipation_W``).
        alignment_W: the stage drivers' mean power over the step [W].
        payload_on: whether the source electronics run.
    """
    bench_payload = min(bench_payload_W, cfg.payload_load_W) if payload_on else 0.0
    payload = cfg.payload_load_W if payload_on else 0.0
    return cfg.base_load_W + payload - bench_payload, bench_payload + alignment_W


@dataclass
class EnergyLedger:
    """Cumulative energy flows of a :class:`Battery` [Wh]; :meth:`residual_Wh` closes them."""

    generated_Wh: float = 0.0
    demanded_Wh: float = 0.0
    served_Wh: float = 0.0
    deficit_Wh: float = 0.0
    stored_Wh: float = 0.0
    charge_loss_Wh: float = 0.0
    discharge_loss_Wh: float = 0.0
    shunted_Wh: float = 0.0

    def residual_Wh(self) -> float:
        """Energy in minus (stored + served + losses + shunted) [Wh]: zero up to rounding."""
        return self.generated_Wh - (self.stored_Wh + self.served_Wh + self.charge_loss_Wh + self.discharge_loss_Wh + self.shunted_Wh)


class Battery:
    """A battery as an energy store with charge and discharge efficiencies.

    The state of charge stays in [0, 1]: a full battery shunts the array's surplus, an empty
    one leaves the load unserved (the deficit). ``min_soc`` is only carried; enforcing it is
    the scheduler's job (:class:`~mission.engine.power_system.PowerSystem` ``min_soc``).

    Args:
        capacity_Wh: energy capacity [Wh], > 0.
        soc: initial state of charge, in [0, 1].
        min_soc: the scheduler's floor, in [0, 1).
        charge_efficiency: stored / charging energy, in (0, 1].
        discharge_efficiency: delivered / drawn energy, in (0, 1].
    """

    def __init__(self, capacity_Wh: float, soc: float = 1.0, min_soc: float = 0.0, charge_efficiency: float = 1.0, discharge_efficiency: float = 1.0):
        if not capacity_Wh > 0:
            raise ValueError(f"Battery: capacity_Wh must be > 0, got {capacity_Wh!r}")
        if not 0.0 <= soc <= 1.0:
            raise ValueError(f"Battery: soc must be in [0, 1], got {soc!r}")
        if not (0.0 < charge_efficiency <= 1.0 and 0.0 < discharge_efficiency <= 1.0):
            raise ValueError("Battery: efficiencies must be in (0, 1]")
        self.capacity_Wh = float(capacity_Wh)
        self.energy_Wh = float(soc) * self.capacity_Wh
        self.min_soc = float(min_soc)
        self.charge_efficiency = float(charge_efficiency)
        self.discharge_efficiency = float(discharge_efficiency)
        self.ledger = EnergyLedger()

    @classmethod
    def from_config(cls, cfg: PowerConfig) -> Battery:
        """The battery of a power section, at its initial state of charge."""
        return cls(cfg.capacity_Wh, cfg.initial_soc, cfg.min_soc, cfg.charge_efficiency, cfg.discharge_efficiency)

    @property
    def soc(self) -> float:
        """State of charge, in [0, 1]."""
        return self.energy_Wh / self.capacity_Wh

    def step(self, dt_s: float, generation_W: float, load_W: float) -> tuple[float, float]:
        """Advance by ``dt_s`` with constant generation and load.

        Args:
            dt_s: step length [s], >= 0.
            generation_W: array output [W], >= 0.
            load_W: total load [W], >= 0.

        Returns:
            ``(soc, deficit_Wh)``: the new state of charge and the load energy that could not
            be served in this step [Wh].
        """
        if dt_s < 0 or generation_W < 0 or load_W < 0:
            raise ValueError(f"Battery.step: dt_s, generation_W and load_W must be >= 0, got {dt_s!r}, {generation_W!r}, {load_W!r}")
        hours = dt_s / SECONDS_PER_HOUR
        gen_Wh, load_Wh = generation_W * hours, load_W * hours
        direct_Wh = min(gen_Wh, load_Wh)
        surplus_Wh, shortfall_Wh = gen_Wh - direct_Wh, load_Wh - direct_Wh
        stored = charge_loss = shunted = drawn = from_battery = 0.0
        if surplus_Wh > 0.0:
            stored = min(surplus_Wh * self.charge_efficiency, self.capacity_Wh - self.energy_Wh)
            stored = max(0.0, stored)
            taken = stored / self.charge_efficiency
            charge_loss, shunted = taken - stored, surplus_Wh - taken
        elif shortfall_Wh > 0.0:
            drawn = shortfall_Wh / self.discharge_efficiency
            if drawn <= self.energy_Wh:
                from_battery = shortfall_Wh  # exactly: no rounding into a tiny deficit
            else:
                drawn = self.energy_Wh
                from_battery = min(shortfall_Wh, drawn * self.discharge_efficiency)
        deficit_Wh = shortfall_Wh - from_battery
        self.energy_Wh = min(self.capacity_Wh, max(0.0, self.energy_Wh + stored - drawn))
        led = self.ledger
        led.generated_Wh += gen_Wh
        led.demanded_Wh += load_Wh
        led.served_Wh += direct_Wh + from_battery
        led.deficit_Wh += deficit_Wh
        led.stored_Wh += stored - drawn
        led.charge_loss_Wh += charge_loss
        led.discharge_loss_Wh += drawn - from_battery
        led.shunted_Wh += shunted
        return self.soc, deficit_Wh
