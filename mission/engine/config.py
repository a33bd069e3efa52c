"""Scenario sections of the mission run: length, sampling, monitoring and scheduling."""

from __future__ import annotations

from dataclasses import dataclass

from ..controllers.config import CONTROLLER_NAMES
from ..errors import ScenarioError
from ..schema import spec

__all__ = ["MissionConfig", "MonitorConfig", "ScheduleConfig"]


@dataclass(frozen=True)
class MonitorConfig:
    """The on-board monitor: compares the measured count rate with what the crystal predicts."""

    interval_s: float = spec(300.0, doc="time between monitor counts while nominal [s]", ge=1, le=86400)
    gate_s: float = spec(1.0, doc="monitor counting gate [s]", ge=1e-3, le=3600)
    trigger_fraction: float = spec(0.9, doc="ask for a recalibration when measured / predicted rate falls below this", gt=0, le=1)
    confirmations: int = spec(2, doc="consecutive low counts needed before asking (guards against noise)", ge=1, le=100)


@dataclass(frozen=True)
class ScheduleConfig:
    """The budgets a recalibration window must fit in."""

    min_soc: float | None = spec(None, doc="state of charge below which no window is granted; null = power.min_soc", ge=0, le=1)
    max_window_s: float = spec(1800.0, doc="longest recalibration window [s]; an unfinished one resumes later", gt=0)
    max_alignment_s_per_orbit: float = spec(2400.0, doc="alignment time allowed per orbit [s]", gt=0)
    pass_guard_s: float = spec(120.0, doc="no window may start this close before a ground pass [s]", ge=0)
    align_during_passes: bool = spec(False, doc="allow alignment during ground passes (the source must deliver then)")
    retry_s: float = spec(120.0, doc="how long a refused request waits before asking again [s]", ge=1, le=86400)
    prepass_check: bool = spec(
        False,
        doc="count once before each ground pass and, if low, recalibrate before it (within these budgets), so the source is at its peak when the key is made",
    )
    prepass_lead_s: float = spec(
        900.0, doc="how long before a pass the pre-pass count is made [s]; a window must end pass_guard_s before the pass", gt=0, le=86400
    )
    prepass_fraction: float = spec(
        0.95, doc="the pre-pass count asks for a recalibration below this share of the predicted rate (one count, no confirmations)", gt=0, le=1
    )
    alignment_target: float = spec(
        0.95,
        doc="a recalibration is done when a measured rate reaches this share of the predicted maximum; above "
        "the uptime threshold (0.9) so that a realigned source does not sit on it (the benchmark keeps the "
        "paper's benchmark.success_fraction)",
        gt=0,
        le=1,
    )


@dataclass(frozen=True)
class MissionConfig:
    """What a mission run covers."""

    orbits: float = spec(15.0, doc="orbits to simulate (15 ~ one day in LEO)", gt=0, le=100_000)
    step_s: float = spec(30.0, doc="time step of the orbit, thermal and power models [s]", ge=1, le=600)
    controllers: tuple[str, ...] = spec(("ha", "sac"), doc="controllers to compare, each in its own run of the same mission")
    timeline_step_s: float = spec(60.0, doc="sampling of timeline.parquet [s]", ge=1, le=86400)
    nominal_temperature_C: float | None = spec(None, doc="crystal temperature defining the nominal pair rate; null = the oven setpoint", ge=-50, le=250)

    def validate(self, path: str) -> None:
        for i, name in enumerate(self.controllers):
            if name not in CONTROLLER_NAMES:
                raise ScenarioError(f"{path}.controllers[{i}]", name, f"must be one of {', '.join(CONTROLLER_NAMES)}")
        if not self.controllers:
            raise ScenarioError(f"{path}.controllers", [], "name at least one controller")
