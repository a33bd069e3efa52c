"""The ``sweep:`` section of a scenario: which fields to vary, over how many seeds, continuous or in chunks.

A sweep is a grid: each entry of ``grid`` names one scenario field by its dotted YAML path
(``power.capacity_Wh``, ``disturbances.events[0].rate_per_day``) and the values to try; the
variants are the Cartesian product of the entries, in file order. Paths are checked against
the scenario schema when the file is loaded (an unknown path is a one-line
:class:`~mission.errors.ScenarioError` naming it); the values are checked by re-parsing each
variant as a whole scenario (:func:`mission.sweep.tasks.build_variants`).

Example::

    sweep:
      seeds: 4                # chunk_orbits: 15 would cut each mission into independent one-day segments
      grid:
        - {path: power.capacity_Wh, values: [100, 200, 400]}
        - {path: disturbances.relaxation_time_h, values: [6, 24]}
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import ScenarioError
from ..schema import spec, split_path

__all__ = ["SweepAxis", "SweepConfig", "check_sweepable", "split_path", "FORBIDDEN"]

#: Fields a sweep may not vary, and what to use instead.
FORBIDDEN = {
    "sweep": "a sweep cannot vary its own settings",
    "seed": "use --seeds (replicates) or --seed (the base seed)",
    "name": "variants share the scenario's name; their values are columns of the tables",
    "mission.orbits": "use --orbits: every variant covers the same orbits",
    "mission.controllers": "use --controllers: every variant runs every controller",
}


@dataclass(frozen=True)
class SweepAxis:
    """One axis of the grid: a scenario field and the values it takes."""

    path: str = spec(doc="dotted YAML path of the field to vary, e.g. power.capacity_Wh or disturbances.events[0].rate_per_day")
    values: tuple[float | bool | str | None, ...] = spec(doc="the values to try, all numbers, all strings or all booleans (null allowed)")

    def validate(self, path: str) -> None:
        check_sweepable(self.path, f"{path}.path")  # the schema walk: Scenario.validate (it knows the root)
        if not self.values:
            raise ScenarioError(f"{path}.values", [], "give at least one value to try")
        kinds = {_kind(v) for v in self.values if v is not None}
        if len(kinds) > 1:
            raise ScenarioError(f"{path}.values", list(self.values), "mixes numbers, strings and booleans; one axis takes one kind of value (null allowed)")
        for i, v in enumerate(self.values):
            if self.values.index(v) != i:
                raise ScenarioError(f"{path}.values[{i}]", v, "appears twice; each value is tried once")


@dataclass(frozen=True)
class SweepConfig:
    """A sweep over scenario variants, seeds and chunks of orbits (``python -m mission.run`` with sweep options)."""

    grid: tuple[SweepAxis, ...] = spec(doc="the fields to vary and their values; the variants are every combination", factory=tuple)
    seeds: int = spec(1, doc="replicates: independent seeds per variant and controller (--seeds overrides)", ge=1, le=100_000)
    chunk_orbits: float | None = spec(
        None,
        doc="null: each task is one continuous mission of the requested length; a "
        "number cuts it into independent segments this long, each from the "
        "initial state (--chunk-orbits overrides)",
        ge=0.1,
        le=100_000,
    )

    def validate(self, path: str) -> None:
        paths = [a.path for a in self.grid]
        for i, p in enumerate(paths):
            if paths.index(p) != i:
                raise ScenarioError(f"{path}.grid[{i}].path", p, "is swept twice; give each field once with all its values")

    @property
    def active(self) -> bool:
        """Whether the section asks for a sweep (a grid, or more than one seed)."""
        return bool(self.grid) or self.seeds > 1

    def variants(self) -> list[tuple[tuple[str, Any], ...]]:
        """Every combination of the grid's values, first axis slowest: ``((path, value), ...)`` each."""
        out: list[tuple[tuple[str, Any], ...]] = [()]
        for axis in self.grid:
            out = [combo + ((axis.path, v),) for combo in out for v in axis.values]
        return out


def _kind(v: Any) -> str:
    if isinstance(v, bool):
        return "bool"
    return "str" if isinstance(v, str) else "number"


def check_sweepable(path: str, where: str) -> None:
    """A :class:`ScenarioError` at ``where`` if ``path`` is malformed or names a field no sweep may vary."""
    tokens = split_path(path, where)
    plain = ".".join(name for name, _ in tokens)
    for bad, why in FORBIDDEN.items():
        if plain == bad or plain.startswith(bad + "."):
            raise ScenarioError(where, path, f"cannot be swept: {why}")
