"""Mechanical disturbances of the coupling bench: vibration events and slow drift.

Each event kind is a Poisson process (or fires on an orbit event, such as the thermal snap at
eclipse exit) that displaces the fibre's optimum by a random vector: lateral components
normal with standard deviation ``lateral_sigma_um`` per axis, axial with ``axial_sigma_um``.
A slow random walk (creep of adhesives and mounts) adds ``drift_um_per_sqrt_h`` per
sqrt(hour) per axis. Pure numpy: the mission's SimPy processes call these.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .schema import spec
from .errors import ScenarioError

__all__ = ["VibrationEvent", "DisturbanceConfig", "displacement", "drift_step", "DEFAULT_EVENTS"]


@dataclass(frozen=True)
class VibrationEvent:
    """One kind of mechanical event that knocks the fibre."""

    name: str = spec(doc="what the event is (e.g. wheel_desaturation)")
    trigger: Literal["poisson", "eclipse_exit"] = spec("poisson", doc="a Poisson process, or once at each eclipse exit")
    rate_per_day: float = spec(0.0, doc="mean events per day (trigger: poisson)", ge=0, le=1e5)
    probability: float = spec(1.0, doc="chance the event happens at each trigger (trigger: eclipse_exit)", ge=0, le=1)
    lateral_sigma_um: float = spec(0.0, doc="standard deviation of the lateral displacement per axis [um]", ge=0, le=1e4)
    axial_sigma_um: float = spec(0.0, doc="standard deviation of the axial displacement [um]", ge=0, le=1e5)


#: Defaults for a ~100 kg LEO satellite: momentum dumps a few times a day (magnetorquer or
#: thruster desaturation), an orbit-keeping burn every few days, and a thermal snap as the
#: structure goes from eclipse to sunlight (a documented source of micro-vibration in LEO,
#: e.g. thermally induced "clanks" of deployables). Magnitudes are chosen so that most events
#: cost a few percent of coupling and some knock the fibre out by more than the 90 % tolerance.
DEFAULT_EVENTS = (
    VibrationEvent("wheel_desaturation", "poisson", 4.0, 1.0, 5.0, 150.0),
    VibrationEvent("thruster_firing", "poisson", 0.3, 1.0, 15.0, 400.0),
    VibrationEvent("eclipse_exit_snap", "eclipse_exit", 0.0, 0.3, 6.0, 100.0),
)


@dataclass(frozen=True)
class DisturbanceConfig:
    """Vibration events and slow drift of the bench."""

    events: tuple[VibrationEvent, ...] = spec(doc="kinds of vibration event", factory=lambda: DEFAULT_EVENTS)
    drift_um_per_sqrt_h: float = spec(0.5, doc="random-walk creep of the optimum per axis [um per sqrt(hour)]", ge=0, le=1e3)

    def validate(self, path: str) -> None:
        names = [e.name for e in self.events]
        for i, name in enumerate(names):
            if names.index(name) != i:
                raise ScenarioError(f"{path}.events[{i}].name", name, "event names must be unique")


def displacement(event: VibrationEvent, rng: np.random.Generator) -> np.ndarray:
    """The random displacement ``(dx, dy, dz)`` of one event [um]."""
    lateral = rng.normal(0.0, event.lateral_sigma_um, 2) if event.lateral_sigma_um > 0 else np.zeros(2)
    axial = rng.normal(0.0, event.axial_sigma_um) if event.axial_sigma_um > 0 else 0.0
    return np.array([lateral[0], lateral[1], axial])


def drift_step(cfg: DisturbanceConfig, dt_s: float, rng: np.random.Generator) -> np.ndarray:
    """One step of the creep random walk over ``dt_s`` [um]."""
    if cfg.drift_um_per_sqrt_h == 0:
        return np.zeros(3)
    return rng.normal(0.0, cfg.drift_um_per_sqrt_h * np.sqrt(dt_s / 3600.0), 3)
