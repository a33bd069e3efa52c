"""The ``benchmark:`` scenario section: the paper's alignment experiment (frozen dataclasses only)."""

from __future__ import annotations

from dataclasses import dataclass

from ..schema import spec

__all__ = ["StartDistribution", "BenchmarkConfig"]


@dataclass(frozen=True)
class StartDistribution:
    """Where a benchmark trial starts: the fibre's position and where the optimum has gone.

    The fibre starts uniformly over a disc of radius ``start_lateral_max_um`` around the stage
    axis and uniformly within ``+/- start_axial_max_um`` of the nominal Z0; the optimum sits
    uniformly over a disc of radius ``optimum_lateral_max_um`` around the axis and within
    ``+/- optimum_axial_max_um`` of Z0 (the paper's fixed source is both optimum spreads = 0).
    """

    start_lateral_max_um: float = spec(40.0, doc="radius of the disc the fibre starts in [um]", ge=0)
    start_axial_max_um: float = spec(1000.0, doc="half-width of the fibre's start range around Z0 [um]", ge=0)
    optimum_lateral_max_um: float = spec(20.0, doc="radius of the disc the optimum is displaced within [um]", ge=0)
    optimum_axial_max_um: float = spec(300.0, doc="half-width of the optimum's axial displacement around Z0 [um]", ge=0)


@dataclass(frozen=True)
class BenchmarkConfig:
    """The paper's experiment: every controller from the same random start points, a fixed source."""

    trials: int = spec(500, doc="number of start points", ge=1, le=1_000_000)
    crystal_temperature_C: float | None = spec(None, doc="crystal temperature [C]; null = the peak-brightness temperature", ge=-50, le=250)
    time_limit_s: float = spec(3600.0, doc="time each controller has, and the AUC horizon T [s] (paper: 60 min)", gt=0)
    success_fraction: float = spec(0.9, doc="aligned when a measured rate reaches this share of the theoretical maximum (paper: 0.9)", gt=0, le=1)
    success_min_counts: int = spec(
        10_000, doc="counts a reading needs to declare alignment; shorter ones are confirmed by a count this long (1 % statistical error)", ge=0
    )
    start: StartDistribution = spec(doc="the distribution of start points", factory=StartDistribution)
    world: bool = spec(
        False,
        doc="run on the scenario's true bench (bench.tilt, bench.aberration) with the on-board "
        "knowledge (onboard: biased estimate, shutter noise, local-peak rule); false = the "
        "paper's ideal bench, exact c_max",
    )
