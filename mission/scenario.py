"""The scenario: one YAML file, validated once into a frozen tree of typed sections.

``load_scenario("scenarios/leo.yaml")`` returns a :class:`Scenario`; every problem with the
file (it is missing, it is not YAML, a key is unknown, a value has the wrong type or is out
of range) raises a :class:`~mission.errors.MissionError` whose one-line message names the
dotted YAML path, the value and what is accepted.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from datetime import timedelta
from pathlib import Path
from typing import Any

import yaml

from .controllers.config import ControllersConfig, OnboardConfig
from .disturbances import DisturbanceConfig
from .engine.config import MissionConfig, MonitorConfig, ScheduleConfig
from .errors import MissionError, ScenarioError
from .experiment.config import BenchmarkConfig
from .link.config import LinkConfig
from .orbit.config import MICIUS_STATIONS, OrbitConfig, StationConfig
from .power import PowerConfig
from .schema import describe, parse, resolve_path, spec, split_path, to_plain
from .source.config import BenchConfig, SourceConfig
from .source.solvable import check_source, check_stage_reaches, lateral_radius_um
from .sweep.config import SweepConfig
from .thermal.config import ThermalConfig
from .yamlio import load_yaml_text, read_yaml_file

#: The most points the model-based controller's coarse search grid may hold (a square of side 2 r_max).
MAX_SEARCH_POINTS = 4_000_000
#: The longest mission one run may cover (orbits x period) [days]: ten years.
MAX_MISSION_DAYS = 3660
#: A scenario's name is a label (any script: "леo", "墨子号", "🛰 test"); its folder under reports/ is
#: :func:`folder_name`'s slug of it. The label itself may not hold what could climb out of a folder.
_MAX_NAME = 64


def _bad_name(name: str) -> str | None:
    """Why ``name`` cannot be a scenario's label, or None."""
    import unicodedata

    if not name.strip():
        return "give a short name (it labels the reports)"
    if len(name) > _MAX_NAME:
        return f"at most {_MAX_NAME} characters"
    if any(unicodedata.category(c).startswith("C") for c in name):
        return "no control or invisible characters (tabs, newlines, ...)"
    if "/" in name or "\\" in name or name.strip().startswith("."):
        return "no '/' or '\\' and no leading '.': it names a folder under reports/"
    return None


def folder_name(name: str) -> str:
    """The report folder for a scenario labelled ``name``: its letters and digits in any script, '-' for the rest.

    ``"leo"`` stays ``leo``; ``"Мицзы 2"`` gives ``Мицзы-2``; ``"墨子号"`` stays; a name of symbols
    only (``"🛰🛰"``) gives ``scenario-`` and 8 hex digits of its SHA-256, so that it is still one folder.
    """
    import hashlib
    import unicodedata

    text = unicodedata.normalize("NFKC", name)
    slug = re.sub(r"[^\w.-]+", "-", text).strip("-.") or ""
    slug = re.sub(r"-{2,}", "-", slug)[:_MAX_NAME]
    return slug or "scenario-" + hashlib.sha256(name.encode("utf-8")).hexdigest()[:8]


__all__ = ["MAX_MISSION_DAYS", "folder_name", "Scenario", "load_scenario", "scenario_from_dict", "dump_scenario", "apply_changes", "parse_assignments"]


@dataclass(frozen=True)
class Scenario:
    """A whole scenario: what is simulated and with which defaults."""

    name: str = spec(
        "scenario", doc="short name, the reports' label in any script; the report folder is a slug of it (letters and digits kept, '-' for the rest)"
    )
    description: str = spec("", doc="what the scenario is for, in a sentence or two")
    seed: int = spec(1, doc="seed of every random stream of a run (numpy SeedSequence)", ge=0)
    source: SourceConfig = spec(doc="the entangled-photon source", factory=SourceConfig)
    bench: BenchConfig = spec(doc="the fibre-coupling bench", factory=BenchConfig)
    mission: MissionConfig = spec(doc="what a mission run covers (mission run)", factory=MissionConfig)
    orbit: OrbitConfig = spec(doc="the orbit: a TLE or mean elements (default: Micius)", factory=OrbitConfig)
    stations: tuple[StationConfig, ...] = spec(doc="ground stations (default: Micius's Nanshan, Delingha, Xinglong)", factory=lambda: MICIUS_STATIONS)
    thermal: ThermalConfig = spec(doc="the lumped thermal network and the crystal oven", factory=ThermalConfig)
    power: PowerConfig = spec(doc="solar array, battery and loads", factory=PowerConfig)
    disturbances: DisturbanceConfig = spec(doc="vibration events and slow drift of the bench", factory=DisturbanceConfig)
    monitor: MonitorConfig = spec(doc="the count-rate monitor that asks for recalibrations", factory=MonitorConfig)
    schedule: ScheduleConfig = spec(doc="the budgets recalibration windows must fit in", factory=ScheduleConfig)
    controllers: ControllersConfig = spec(doc="the alignment controllers' settings", factory=ControllersConfig)
    link: LinkConfig = spec(doc="the quantum downlink and the secure key made over it (mission.link, mission.qkd)", factory=LinkConfig)
    onboard: OnboardConfig = spec(
        doc="what the flight software knows: the peak-rate estimate, the measured noise, the "
        "local-peak rule (controllers, monitor and scheduler read only this)",
        factory=OnboardConfig,
    )
    benchmark: BenchmarkConfig = spec(doc="the alignment benchmark (mission benchmark)", factory=BenchmarkConfig)
    sweep: SweepConfig = spec(doc="variants, seeds and chunks of a sweep (mission run with --seeds/--workers)", factory=SweepConfig)

    def replace(self, _where: str = "scenario.replace", /, **changes: Any) -> Scenario:
        """A new scenario with fields changed by dotted path, validated like a file.

        Example: ``scenario.replace(**{"thermal.oven.setpoint_C": 30, "stations[0].min_elevation_deg": 15})``.

        Raises:
            ScenarioError: a path names no field, or a value is invalid (the same one-line
                messages as a YAML file gets).
        """
        return scenario_from_dict(apply_changes(to_plain(self), changes, _where))

    def check_windows(self, controllers: tuple[str, ...] | list[str]) -> None:
        """The schedule's windows must fit one step of every controller that will fly (the scenario's
        ``mission.controllers``, or the ones a command or the API names)."""
        mission_step = self.controllers.sac_mission.t_step_s
        steps = {"sac": self.controllers.sac.t_step_s, "sac_mission": mission_step, "sac_mission_zero": mission_step, "sac_alone": mission_step}
        step = max([steps.get(name, 1.0) for name in controllers] or [1.0])
        for name in ("max_window_s", "max_alignment_s_per_orbit"):
            value = getattr(self.schedule, name)
            if value < step:
                raise ScenarioError(
                    f"schedule.{name}",
                    value,
                    f"shorter than one controller step ({step:g} s): no recalibration could ever make progress; allow at least {step:g} s",
                )

    def check_span(self, orbits: float, where: str = "mission.orbits") -> None:
        """A mission of ``orbits`` orbits must fit the shipped ephemeris and :data:`MAX_MISSION_DAYS`."""
        from .orbit.config import orbit_period_estimate_s, orbit_start_utc
        from .orbit.elements import EPHEMERIS_RANGE_UTC

        start = orbit_start_utc(self.orbit)
        days = orbits * orbit_period_estimate_s(self.orbit) / 86400.0
        if days > MAX_MISSION_DAYS:
            raise ScenarioError(where, orbits, f"{days:.0f} days of mission; at most {MAX_MISSION_DAYS} days (split longer studies into runs)")
        first, last = EPHEMERIS_RANGE_UTC
        end = start + timedelta(days=days)
        if start < first or end > last:
            raise ScenarioError(
                "orbit.start_utc",
                start.isoformat(),
                f"the mission ({start:%Y-%m-%d} to {end:%Y-%m-%d}) must lie within the shipped Sun ephemeris (DE421: {first:%Y-%m-%d} to {last:%Y-%m-%d})",
            )

    @property
    def folder(self) -> str:
        """The report folder's name for this scenario (:func:`folder_name` of its label)."""
        return folder_name(self.name)

    def validate(self, path: str) -> None:
        """Cross-section checks: sweep paths that name no field, budgets that can never be met."""
        why = _bad_name(self.name)
        if why is not None:
            raise ScenarioError("name", self.name, why)
        for i, axis in enumerate(self.sweep.grid):
            resolve_path(Scenario, axis.path, f"sweep.grid[{i}].path")
        self.check_span(self.mission.orbits, "mission.orbits")
        self.check_windows(self.mission.controllers)
        # The physics' own solvability (issue 24): a phase-matching solution, an optimum in the stage's reach.
        check_source(self.source, "source")
        start = self.benchmark.start
        check_stage_reaches(
            self.bench,
            2 * self.source.pump.wavelength_nm,
            start.optimum_lateral_max_um,
            start.optimum_axial_max_um,
            "benchmark.start.optimum_lateral_max_um and optimum_axial_max_um",
        )
        spacing = self.controllers.model.search_spacing_fraction * lateral_radius_um(self.bench, 2 * self.source.pump.wavelength_nm)
        points = (2 * math.ceil(self.bench.stage.r_max_um / spacing) + 1) ** 2
        if points > MAX_SEARCH_POINTS:
            raise ScenarioError(
                "controllers.model.search_spacing_fraction",
                self.controllers.model.search_spacing_fraction,
                f"a coarse-search grid {spacing:.3g} um apart over the stage's {self.bench.stage.r_max_um:g} um "
                f"radius has {points:.3g} points (at most {MAX_SEARCH_POINTS:.0e}); use a larger fraction",
            )

        s = self.schedule
        floor = s.min_soc if s.min_soc is not None else self.power.min_soc
        if floor >= 1.0:
            raise ScenarioError(
                "schedule.min_soc" if s.min_soc is not None else "power.min_soc",
                floor,
                "a window needs the charge at or above this floor, which a battery never exceeds; use < 1",
            )
        names = [st.name for st in self.stations]
        for i, over in enumerate(self.link.stations):
            if over.name not in names:
                raise ScenarioError(f"link.stations[{i}].name", over.name, f"must name a station ({', '.join(names)})")
        for i, name in enumerate(self.link.dual_stations):
            if name not in names:
                raise ScenarioError(f"link.dual_stations[{i}]", name, f"must name a station ({', '.join(names)})")
        if self.link.mode == "dual" and not self.link.dual_stations and len(names) < 2:
            raise ScenarioError("link.mode", "dual", "a dual downlink needs two stations: add one or use single")
        bench_W = self.thermal.bench.dissipation_W
        if bench_W > self.power.payload_load_W:
            raise ScenarioError(
                "thermal.bench.dissipation_W",
                bench_W,
                f"the bench's heat is part of power.payload_load_W ({self.power.payload_load_W:g} W), "
                "so it cannot exceed it; lower it or raise the payload load",
            )


def apply_changes(plain: dict[str, Any], changes: dict[str, Any], where: str = "scenario.replace") -> dict[str, Any]:
    """A copy of the plain scenario mapping with each dotted ``path: value`` set (checked against the schema)."""
    import copy

    out = copy.deepcopy(plain)
    for path, value in changes.items():
        resolve_path(Scenario, path, where, containers=True)  # unknown fields: one line naming the path and the keys
        node: Any = out
        tokens = split_path(path, where)
        for i, (name, index) in enumerate(tokens):
            last = i == len(tokens) - 1
            if last and index is None:
                node[name] = value
                break
            child = node.get(name)
            if child is None:
                child = node[name] = {} if index is None else []
            if index is not None:
                if index >= len(child):
                    raise ScenarioError(path, value, f"{name} has {len(child)} entries; index {index} is past its end")
                if last:
                    child[index] = value
                    break
                child = child[index]
            node = child
    return out


def parse_assignments(items: list[str] | tuple[str, ...], where: str = "--set") -> dict[str, Any]:
    """``["a.b=1", "c=x"]`` -> ``{"a.b": 1, "c": "x"}``, each value read as YAML (``30``, ``true``, ``[1, 2]``)."""
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise MissionError(f"{where} {item!r}: write PATH=VALUE, e.g. {where} thermal.oven.setpoint_C=30")
        key, text = (part.strip() for part in item.split("=", 1))
        try:
            value = load_yaml_text(text, f"{where} {key}") if text else ""
        except MissionError:
            value = text  # not YAML on its own (e.g. a: b): the schema checks it as a string
        out[key] = value
    return out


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
    data = read_yaml_file(path)
    return scenario_from_dict(data)


def dump_scenario(scenario: Scenario) -> str:
    """The resolved scenario (every default filled in) as YAML, for provenance."""
    return yaml.safe_dump(to_plain(scenario), sort_keys=False, allow_unicode=True)


def reference_markdown() -> str:
    """The scenario reference table (README), generated from the schema itself."""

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


if __name__ == "__main__":  # python -m mission.scenario: see mission.cli.scenario
    import sys

    from mission.cli.scenario import main

    sys.exit(main())
