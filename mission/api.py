"""The Python API, for notebooks and scripts: scenarios in, pandas DataFrames out.

Example::

    import mission

    scenario = mission.load_scenario("scenarios/leo.yaml").replace(**{"thermal.oven.setpoint_C": 30})
    result = mission.simulate(scenario, controllers=["ha", "model"], orbits=3)
    result.summary                      # one row per controller
    ha = result.timeline_of("ha")      # one controller's samples, indexed by UTC time
    ha.loc["2017-05-22 01:00":"2017-05-22 02:00"]
    bench = mission.benchmark(scenario, controllers=["oracle", "ha"], trials=50)
    bench.auc                           # the modified AUC per controller

Nothing here writes files unless asked (``out=``); the command-line tools call the same jobs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .scenario import Scenario, scenario_from_dict
from .scenario import load_scenario as _load_file

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["load_scenario", "simulate", "benchmark", "SimulationResult", "BenchmarkResult", "PASS_COLUMNS"]

#: The first columns of :attr:`SimulationResult.passes`; then the link and key columns of
#: :mod:`mission.reporting.key` (``arm_loss_culmination_dB``, ``arm_loss_mean_dB``, ``keyed_s``, ``partner``,
#: ``partner_loss_mean_dB``, and per controller ``coincidences_<c>``, ``qber_<c>``, ``sifted_bits_<c>``,
#: ``secure_bits_asymptotic_<c>``, ``secure_bits_<c>``, ``window_ns_<c>``).
PASS_COLUMNS = ["station", "rise_utc", "set_utc", "start_s", "end_s", "duration_s", "max_elevation_deg", "in_eclipse"]


def load_scenario(source: str | Path | Mapping[str, Any] | Scenario | None = None) -> Scenario:
    """A validated scenario from a YAML path, a plain mapping, a Scenario, or None (the embedded defaults)."""
    if source is None:
        return Scenario()
    if isinstance(source, Scenario):
        return source
    if isinstance(source, Mapping):
        return scenario_from_dict(dict(source))
    return _load_file(source)


@dataclass(frozen=True)
class SimulationResult:
    """A mission run's tables.

    Attributes:
        summary: one row per controller (uptime, AUC of the recalibrations, energy, secure key per day, ...).
        recalibrations: one row per recalibration window.
        passes: one row per ground pass (station, rise/set UTC, maximum elevation, duration), its link loss and,
            per controller, its coincidences, QBER, sifted and secure bits (:mod:`mission.reporting.key`).
        timeline: the sampled state, one row per (controller, sample), indexed by UTC time (each
            time appears once per controller: slice one controller's with :meth:`timeline_of`).
        vibrations: the vibration events (the same for every controller).
        start_utc: the mission's ``t = 0``.
    """

    summary: pd.DataFrame
    recalibrations: pd.DataFrame
    passes: pd.DataFrame
    timeline: pd.DataFrame
    vibrations: pd.DataFrame
    start_utc: pd.Timestamp

    @property
    def controllers(self) -> list[str]:
        """The controllers flown, in order."""
        return [str(c) for c in self.summary.controller] if "controller" in self.summary else []

    def timeline_of(self, controller: str) -> pd.DataFrame:
        """``controller``'s timeline: one row per sample, a unique, increasing UTC index (slice it by time).

        Raises:
            MissionError: ``controller`` did not fly in this run (the message lists those that did).
        """
        from .errors import MissionError

        if controller not in self.controllers:
            raise MissionError(f"timeline_of({controller!r}): not flown in this run; choose from {', '.join(self.controllers) or 'none'}")
        mine = self.timeline[self.timeline.controller == controller]
        return mine.drop(columns="controller").sort_index(kind="stable")


@dataclass(frozen=True)
class BenchmarkResult:
    """The alignment benchmark's tables: ``trials`` (one row per trial and controller) and ``auc``."""

    trials: pd.DataFrame
    auc: pd.DataFrame


def _utc_start(scenario: Scenario) -> pd.Timestamp:
    import pandas as pd

    from .orbit.ephemeris import start_time

    return pd.Timestamp(start_time(scenario.orbit).utc_datetime()).tz_convert("UTC")


def simulate(
    scenario: Scenario | str | Path | Mapping[str, Any] | None = None,
    controllers: Sequence[str] | None = None,
    orbits: float | None = None,
    seed: int | None = None,
    out: str | Path | None = None,
) -> SimulationResult:
    """Fly the mission with each controller (the same orbit, temperatures and vibrations) and tabulate it.

    Args:
        scenario: a Scenario, a YAML path, a mapping, or None for the embedded defaults.
        controllers: registry names (default: the scenario's ``mission.controllers``).
        orbits: orbits to simulate (default: ``mission.orbits``).
        seed: the run's seed (default: the scenario's).
        out: also write the run folder (tables, figures, ``report.html``) here; a folder that holds
            another run is refused (:mod:`mission.reporting.outdir`).
    """
    import pandas as pd

    from .controllers.registry import check_names
    from .engine.run import orbit_for, run_mission
    from .errors import MissionError

    sc = load_scenario(scenario)
    names = check_names(controllers if controllers is not None else sc.mission.controllers, "controllers")
    sc.check_windows(names)
    n = sc.mission.orbits if orbits is None else float(orbits)
    if not n > 0:
        raise MissionError(f"orbits={n!r}: must be > 0")
    seed = sc.seed if seed is None else int(seed)
    if out is not None:
        from .engine.job import mission_job
        from .reporting.outdir import claim

        with claim(out, "run", command="mission.simulate (python API)"):  # one run per folder, as the commands
            run = mission_job(sc, names, seed, n, Path(out), argv=["(python API)"])
        results, orbit = run.results, run.orbit
    else:
        orbit = orbit_for(sc, n)
        results = [run_mission(sc, name, seed, n, orbit) for name in names]
    start = _utc_start(sc)
    summary = pd.DataFrame([r.summary for r in results])
    recal = pd.DataFrame([row for r in results for row in r.recalibrations])
    timeline = pd.DataFrame([{"controller": r.controller, **row} for r in results for row in r.timeline])
    if len(timeline):
        timeline.index = pd.DatetimeIndex(start + pd.to_timedelta(timeline["time_s"], unit="s"), name="utc")
    stations = [st.name for st in sc.stations]
    passes = pd.DataFrame(
        [
            {
                "station": stations[p.station_index] if p.station_index < len(stations) else str(p.station_index),
                "rise_utc": start + pd.Timedelta(seconds=p.start_s),
                "set_utc": start + pd.Timedelta(seconds=p.end_s),
                "start_s": p.start_s,
                "end_s": p.end_s,
                "duration_s": p.duration_s,
                "max_elevation_deg": p.max_elevation_deg,
                "in_eclipse": p.in_eclipse,
            }
            for p in orbit.passes
        ],
        columns=PASS_COLUMNS,
    )
    from .reporting.key import key_table, rates_of
    from .reporting.passes import pass_frame

    keys = key_table(sc, orbit, pass_frame(sc, orbit), rates_of(results))  # the link and key of each pass
    passes = pd.concat([passes, keys.set_axis(passes.index)], axis=1)
    vibrations = pd.DataFrame(results[0].vibrations) if results else pd.DataFrame()
    return SimulationResult(summary, recal, passes, timeline, vibrations, start)


def benchmark(
    scenario: Scenario | str | Path | Mapping[str, Any] | None = None,
    controllers: Sequence[str] | None = None,
    trials: int | None = None,
    seed: int | None = None,
    workers: int = 1,
    out: str | Path | None = None,
) -> BenchmarkResult:
    """The paper's alignment experiment: every controller from the same random start points.

    Args:
        scenario: a Scenario, a YAML path, a mapping, or None for the embedded defaults.
        controllers: registry names (default: all of them).
        trials: start points (default: ``benchmark.trials``).
        seed: the seed (default: the scenario's).
        workers: processes; the tables do not depend on it.
        out: also write ``trials.csv``, ``auc.csv``, the ROC plot and provenance here.
    """
    from .controllers.config import CONTROLLER_NAMES
    from .errors import MissionError
    from .experiment.tables import auc_table
    from .experiment.trials import run_benchmark

    sc = load_scenario(scenario)
    names = list(controllers) if controllers is not None else list(CONTROLLER_NAMES)
    n = sc.benchmark.trials if trials is None else int(trials)
    if n < 1:
        raise MissionError(f"trials={n}: must be >= 1")
    seed = sc.seed if seed is None else int(seed)
    if out is not None:
        from .experiment.job import benchmark_job
        from .reporting.outdir import claim

        with claim(out, "benchmark", command="mission.benchmark (python API)"):
            run = benchmark_job(sc, names, n, seed, Path(out), workers=workers, progress=False, argv=["(python API)"])
        return BenchmarkResult(run.trials, run.auc)
    table = run_benchmark(sc, names, n, seed, workers=workers, progress=False)
    return BenchmarkResult(table, auc_table(table, sc.benchmark.time_limit_s))
