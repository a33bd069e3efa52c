"""A hostile user's ``--set`` on the sections added since issue 24 was filed (issue 24, what was left).

The on-board knowledge (``onboard:``), the world's coupling (``bench.tilt``, ``bench.aberration``,
``benchmark.world``) and the downlink and key (``link:``, ``link.qkd``): every field, generated from
the schema, gets NaN and infinity (YAML's and Python's spellings), an overflowing literal, a
denormal, a string, a list, a mapping, a list holding NaN and an empty value. Each is accepted or refused in one line that
names the field, through the same path as ``mission validate --set`` (the value read as YAML, then
the schema). The physics of the odd values the schema accepts is in the tests of each module
(``tests/qkd/test_bbm92.py``, ``tests/link/test_link.py``, ``tests/source/test_world_coupling.py``).
"""

from __future__ import annotations

import math

import pytest

from mission.errors import MissionError
from mission.scenario import Scenario, load_scenario, parse_assignments
from mission.schema import describe

SECTIONS = ("onboard.", "link.", "bench.tilt.", "bench.aberration.", "benchmark.world")
VALUES = [".nan", "inf", "-.inf", "1e309", "1e-320", "abc", "[1, 2]", "{a: 1}", "''", "[.nan, 0]"]


def _fields() -> list[str]:
    return [d.path.replace("[]", "[0]") for d in describe(Scenario) if d.path.startswith(SECTIONS) and d.type not in ("mapping", "list of mappings")]


def _value_at(obj, path: str):
    for part in path.split("."):
        name, _, index = part.partition("[")
        obj = getattr(obj, name)
        if index:
            obj = obj[int(index.rstrip("]"))]
    return obj


def _finite(value) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, (tuple, list)):
        return all(_finite(v) for v in value)
    return True


def test_every_new_field_takes_hostile_values_or_refuses_them_in_one_line():
    base = load_scenario("scenarios/mismatch_strong.yaml")
    fields = _fields()
    assert len(fields) >= 60  # onboard 8, link ~50, the world's tilt and aberration 6, benchmark.world
    tried = refused = 0
    for path in fields:
        for text in VALUES:
            tried += 1
            try:
                sc = base.replace("--set", **parse_assignments([f"{path}={text}"]))
            except MissionError as exc:
                refused += 1
                assert "\n" not in str(exc) and path.split("[")[0].split(".")[-1] in str(exc), (path, text, str(exc))
                continue
            value = _value_at(sc, path)
            assert _finite(value), f"{path}={text} was accepted as {value!r}: a non-finite number reached the physics"
    assert refused > 0.8 * tried, (refused, tried)  # most are refused; the rest (a denormal, ...) are valid
    print(f"{tried} tried, {refused} refused in one line, {tried - refused} accepted (finite)")


@pytest.mark.parametrize(
    "item",
    [
        "onboard=5",
        "onboard=[]",
        "link=abc",
        "link.qkd=1",
        "link.stations=[{}]",
        "link.stations=[{name: Nowhere}]",
        "link.stations=[{name: Nanshan}, {name: Nanshan}]",
        "link.dual_stations=[Nanshan, Nanshan]",
        "link.dual_stations=[Nanshan]",
        "link.mode=DUAL",
        "bench.tilt.static_mrad=[1, 2, 3]",
        "bench.aberration=5",
        "onboard..peak_rate_bias=1",
        "onboard.nope=1",
        "onboard.peak_rate_bias.x=1",
    ],
)
def test_a_malformed_section_or_path_is_one_line(item):
    base = load_scenario("scenarios/mismatch_strong.yaml")
    with pytest.raises(MissionError) as err:
        base.replace("--set", **parse_assignments([item]))
    assert "\n" not in str(err.value)
