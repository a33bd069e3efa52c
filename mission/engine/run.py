"""The mission engine: one SimPy run of (scenario, controller, seed) and what it recorded.

``run_mission(scenario, "ha", seed=1)`` builds the SimPy environment, the
:class:`~mission.engine.satellite.Satellite` (orbit events, thermal, power, disturbances)
and the :class:`~mission.engine.alignment.Recalibrator` (monitor, scheduler, controller),
runs it for ``mission.orbits`` orbits and returns plain records. The orbit does not depend on
the controller, and every source of randomness draws from its own named stream of the seed
(:mod:`mission.streams`: ``creep``, ``event:<name>``, ``monitor``, ``alignment``), none keyed
by the controller, so every controller faces the same mission.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import simpy

from ..controllers.registry import make_controller
from ..metrics import alignment_stats
from ..source.model import SourceModel
from ..streams import ALIGNMENT, MONITOR, PREPASS, stream
from .alignment import Recalibrator
from .orbitdata import OrbitData, orbit_data
from .satellite import Satellite

if TYPE_CHECKING:
    import pandas as pd

    from ..orbit.config import OrbitConfig
    from ..scenario import Scenario

__all__ = ["MissionResult", "run_mission", "orbit_for", "orbit_period_s", "summarise"]


@dataclass
class MissionResult:
    """Everything one run recorded (plain lists of dicts; tables are built by the reports)."""

    scenario: str
    controller: str
    seed: int
    orbits: float
    duration_s: float
    summary: dict
    recalibrations: list[dict] = field(default_factory=list)
    timeline: list[dict] = field(default_factory=list)
    vibrations: list[dict] = field(default_factory=list)
    #: the pair rate of each step overlapping a pass: (step starts [s], pairs into the fibre [1/s]).
    pass_rates: tuple[list[float], list[float]] = ((), ())  # type: ignore[assignment]
    #: the key of each pass (:func:`mission.reporting.key.key_table` for this controller), which the summary sums.
    pass_key: pd.DataFrame | None = None


def orbit_period_s(orbit_cfg: OrbitConfig) -> float:
    """The orbital period of an orbit section [s] (from SGP4's mean motion)."""
    from ..orbit.track import compute_track

    return compute_track(orbit_cfg, (), 600.0, 60.0).period_s


def orbit_for(scenario: Scenario, orbits: float | None = None) -> OrbitData:
    """The orbit of a run (computed once, shared by the controllers)."""
    n = scenario.mission.orbits if orbits is None else orbits
    duration = n * orbit_period_s(scenario.orbit)
    return orbit_data(scenario.orbit, scenario.stations, duration, scenario.mission.step_s)


def run_mission(
    scenario: Scenario,
    controller: str,
    seed: int | None = None,
    orbits: float | None = None,
    orbit: OrbitData | None = None,
    progress=None,
    timeline: bool = True,
    stepping: str = "batch",
) -> MissionResult:
    """Run the mission with one controller.

    Args:
        scenario: the validated scenario.
        controller: a controller name (``ha``, ``sac``, ``model``, ``spsa``, ``oracle``).
        seed: the run's seed (default: the scenario's).
        orbits: orbits to simulate (default: ``mission.orbits``).
        orbit: a precomputed orbit (from :func:`orbit_for`) to share between controllers.
        progress: called with the number of orbits done since the last call (a progress bar's ``update``).
        timeline: record the timeline (a sweep's long tasks do not: it grows with the run).
        stepping: ``"batch"`` (lazy batches of steps) or ``"reference"`` (one SimPy event per
            step, the 30-s reference; the same mission, the same numbers).
    """
    seed = scenario.seed if seed is None else seed
    n = scenario.mission.orbits if orbits is None else orbits
    orbit = orbit_for(scenario, n) if orbit is None else orbit
    duration = n * orbit.period_s
    model = SourceModel.from_config(scenario.source, scenario.bench)
    env = simpy.Environment()
    sat = Satellite(env, scenario, orbit, model, seed, duration, timeline=timeline, stepping=stepping)
    recal = Recalibrator(sat, make_controller(controller, scenario), stream(seed, ALIGNMENT), stream(seed, MONITOR), stream(seed, PREPASS))
    done = 0.0
    while done < n:  # run orbit by orbit so a progress bar can follow
        step = min(1.0, n - done)
        env.run(until=(done + step) * orbit.period_s)
        done += step
        if progress is not None:
            progress(step)
    sat.sync(duration)
    recal.close()  # a recalibration still under way when the run ends is recorded, unfinished
    sat.flush()
    from ..reporting.key import mission_key  # defers pandas, as the reports do

    key, pass_key = mission_key(scenario, orbit, controller, sat.recorder.pass_rates, duration)
    summary = summarise(scenario, controller, seed, n, duration, sat, recal.records, key)
    rec = sat.recorder
    return MissionResult(scenario.name, controller, seed, n, duration, summary, recal.records, rec.timeline, rec.vibrations, rec.pass_rates, pass_key)


def summarise(scenario: Scenario, controller: str, seed: int, orbits: float, duration_s: float, sat: Satellite, records: list[dict], key: dict) -> dict:
    """One summary row of a run; ``key``: the secure key made in its passes (:func:`mission.reporting.key.mission_key`)."""
    horizon = scenario.benchmark.time_limit_s
    stats = alignment_stats([r["time_to_align_s"] for r in records], horizon)
    rec, power = sat.recorder, sat.power
    pass_total = rec.uptime_s["pass_total"]
    handed = [bool(r["fallback"]) for r in records if r.get("fallback") is not None]  # sac_mission's hand-overs
    return {
        "scenario": scenario.name,
        "controller": controller,
        "orbits": orbits,
        "seed": seed,
        "recalibrations": len(records),
        "aligned_fraction": stats["aligned_fraction"],
        "handed_on_fraction": sum(handed) / len(handed) if handed else float("nan"),
        "alignment_auc": stats["auc"],
        "median_time_to_align_s": stats["median_time_to_align_s"],
        "uptime": rec.uptime_s["all"] / duration_s,
        "pass_uptime": rec.uptime_s["pass"] / pass_total if pass_total > 0 else float("nan"),
        "pass_time_s": pass_total,
        "pairs_delivered_in_passes": rec.pairs_in_passes,
        "alignment_energy_Wh": rec.energy["alignment_Wh"],
        "heater_energy_Wh": rec.energy["heater_Wh"],
        "energy_deficit_Wh": rec.energy["deficit_Wh"],
        "min_state_of_charge": power.min_soc_seen,
        "vibration_events": len(rec.vibrations),
        "travel_held_s": rec.travel_held_s,
        **key,
    }
