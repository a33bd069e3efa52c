"""The scenario: one YAML file, validated once into a frozen tree of typed sections.

``load_scenario("scenarios/leo.yaml")`` returns a :class:`Scenario`; every problem with the
file (it is missing, it is not YAML, a key is unknown, a value has the wrong type or is out
of range) raises a :class:`~mission.errors.MissionError` whose one-line message names the
dotted YAML path, the value and what is accepted.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .config import parse, spec, to_plain
from .errors import MissionError, ScenarioError
from .controllers.params import BenchmarkConfig, ControllersConfig
from .disturbances import DisturbanceConfig
from .engine.params import MissionConfig, MonitorConfig, ScheduleConfig
from .orbit.params import MICIUS_STATIONS, OrbitConfig, StationConfig
from .power import PowerConfig
from .thermal.params import ThermalConfig
from .source.params import BenchConfig, SourceConfig
from .sweep.params import SweepConfig

__all__ = ["Scenario", "load_scenario", "scenario_from_dict", "dump_scenario"]


@dataclass(frozen=True)
class Scenario:
    """A whole scenario: what is simulated and with which defaults."""

    name: str = spec("scenario", doc="short name, used for report folders")
    description: str = spec("", doc="what the scenario is for, in a sentence or two")
    seed: int = spec(1, doc="seed of every random stream of a run (numpy SeedSequence)", ge=0)
    source: SourceConfig = spec(doc="the entangled-photon source", factory=SourceConfig)
    bench: BenchConfig = spec(doc="the fibre-coupling bench", factory=BenchConfig)
    mission: MissionConfig = spec(doc="what a mission run covers (python -m mission.run)", factory=MissionConfig)
    orbit: OrbitConfig = spec(doc="the orbit: a TLE or mean elements (default: Micius)", factory=OrbitConfig)
    stations: tuple[StationConfig, ...] = spec(doc="ground stations (default: Micius's Nanshan, Delingha, Xinglong)",
                                               factory=lambda: MICIUS_STATIONS)
    thermal: ThermalConfig = spec(doc="the lumped thermal network and the crystal oven", factory=ThermalConfig)
    power: PowerConfig = spec(doc="solar array, battery and loads", factory=PowerConfig)
    disturbances: DisturbanceConfig = spec(doc="vibration events and slow drift of the bench", factory=DisturbanceConfig)
    monitor: MonitorConfig = spec(doc="the count-rate monitor that asks for recalibrations", factory=MonitorConfig)
    schedule: ScheduleConfig = spec(doc="the budgets recalibration windows must fit in", factory=ScheduleConfig)
    controllers: ControllersConfig = spec(doc="the alignment controllers' settings", factory=ControllersConfig)
    benchmark: BenchmarkConfig = spec(doc="the alignment benchmark (python -m mission.benchmark)", factory=BenchmarkConfig)
    sweep: SweepConfig = spec(doc="variants, seeds and chunks of a sweep (python -m mission.run with --seeds/--workers)",
                              factory=SweepConfig)

    def validate(self, path: str) -> None:
        """Cross-section checks: budgets that can never be met."""
        sac = self.controllers.sac
        s = self.schedule
        step = sac.t_step_s if "sac" in self.mission.controllers else 1.0
        for name in ("max_window_s", "max_alignment_s_per_orbit"):
            value = getattr(s, name)
            if value < step:
                raise ScenarioError(f"schedule.{name}", value, f"shorter than one controller step ({step:g} s): no "
                                    f"recalibration could ever make progress; allow at least {step:g} s")
        floor = s.min_soc if s.min_soc is not None else self.power.min_soc
        if floor >= 1.0:
            raise ScenarioError("schedule.min_soc" if s.min_soc is not None else "power.min_soc", floor,
                                "a window needs the charge at or above this floor, which a battery never exceeds; use < 1")
        bench_W = self.thermal.bench.dissipation_W
        if bench_W > self.power.payload_load_W:
            raise ScenarioError("thermal.bench.dissipation_W", bench_W,
                                f"the bench's heat is part of power.payload_load_W ({self.power.payload_load_W:g} W), "
                                "so it cannot exceed it; lower it or raise the payload load")


def scenario_from_dict(data: Any) -> Scenario:
    """Validate a plain mapping (e.g. from ``yaml.safe_load``) into a :class:`Scenario`."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ScenarioError("scenario", type(data).__name__, "the file must hold a YAML mapping of sections (source:, bench:, ...)")
    return parse(Scenario, data)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    Raises:
        MissionError: the file is missing or is not valid YAML.
        ScenarioError: a field is unknown, of the wrong type or out of range.
    """
    p = Path(path)
    if not p.is_file():
        raise MissionError(f"scenario file {str(p)!r} not found: give the path of a YAML scenario, e.g. scenarios/leo.yaml")
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise MissionError(f"{p}: not valid YAML{where}: {problem}") from None
    except UnicodeDecodeError:
        raise MissionError(f"{p}: not a text file; a scenario is a UTF-8 YAML file") from None
    return scenario_from_dict(data)


def dump_scenario(scenario: Scenario) -> str:
    """The resolved scenario (every default filled in) as YAML, for provenance."""
    return yaml.safe_dump(to_plain(scenario), sort_keys=False, allow_unicode=True)


def reference_markdown() -> str:
    """The scenario reference table (README), generated from the schema itself."""
    from .config import describe

    rows = ["| field | type | default | meaning |", "|---|---|---|---|"]
    for d in describe(Scenario):
        doc = d.doc.replace("|", "\\|")
        default = d.default.replace("|", "\\|")
        rows.append(f"| `{d.path}` | {d.type} | {default} | {doc} |")
    return "\n".join(rows)


START, END = "<!-- scenario-reference:start -->", "<!-- scenario-reference:end -->"


def update_readme(path: str | Path) -> None:
    """Replace the README's scenario reference block with one generated from the schema."""
    p = Path(path)
    text = p.read_text(encoding="utf-8")
    if START not in text or END not in text:
        raise MissionError(f"{p}: no {START} ... {END} block to fill")
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    p.write_text(f"{head}{START}\n{reference_markdown()}\n{END}{tail}", encoding="utf-8")


if __name__ == "__main__":  # python -m mission.scenario --reference | --update-readme README.md
    import sys

    if sys.argv[1:] == ["--reference"]:
        print(reference_markdown())
    elif len(sys.argv) == 3 and sys.argv[1] == "--update-readme":
        update_readme(sys.argv[2])
    else:
        print("usage: python -m mission.scenario --reference | --update-readme README.md")
