"""Scenario loading: typed sections, defaults, and one clear error for every kind of bad input."""

import dataclasses
from pathlib import Path
from typing import Union, get_args, get_origin, get_type_hints

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mission.errors import MissionError, ScenarioError
from mission.scenario import Scenario, dump_scenario, load_scenario, scenario_from_dict
from mission.schema import describe

ROOT = Path(__file__).resolve().parents[1]
LEO = yaml.safe_load((ROOT / "scenarios" / "leo.yaml").read_text())


def test_leo_and_smoke_load():
    leo = load_scenario(ROOT / "scenarios" / "leo.yaml")
    assert leo.name == "leo" and leo.source.crystal.length_mm == 10.0
    assert leo.source.pair_rate_per_mW_hz == 1e6  # written "1.0e+6" in YAML
    smoke = load_scenario(ROOT / "scenarios" / "smoke.yaml")
    assert smoke.bench.stage.speed_um_per_s > 0


def test_resolved_scenario_round_trips():
    leo = load_scenario(ROOT / "scenarios" / "leo.yaml")
    assert scenario_from_dict(yaml.safe_load(dump_scenario(leo))) == leo


def test_numbers_written_the_pyyaml_way_are_coerced():
    # PyYAML (YAML 1.1) reads 1e6 without a dot as the string "1e6".
    s = scenario_from_dict({"source": {"pair_rate_per_mW_hz": "1e6"}})
    assert s.source.pair_rate_per_mW_hz == 1e6


@pytest.mark.parametrize(
    "data, message",
    [
        ({"source": {"crystal": {"length_mm": -5}}}, r"^source\.crystal\.length_mm=-5\.0: must be > 0"),
        ({"source": {"crystal": {"lenght_mm": 5}}}, r"^source\.crystal\.lenght_mm=5: unknown key; did you mean 'length_mm'\?"),
        ({"source": {"crystal": {"length_mm": "ten"}}}, r"^source\.crystal\.length_mm='ten': expected a number"),
        ({"source": {"detector": {"efficiency": 1.5}}}, r"^source\.detector\.efficiency=1\.5: must be > 0 and <= 1"),
        ({"bench": {"stage": {"z_min_um": 500, "z_max_um": 100}}}, r"^bench\.stage\.z_max_um=100\.0: must exceed z_min_um=500"),
        ({"bench": "wide"}, r"^bench='wide': expected a mapping"),
        ({"seed": True}, r"^seed=True: expected a number"),
        ({"seed": 1.5}, r"^seed=1\.5: expected a whole number"),
        (
            {"bench": {"input_fibre": {"focal_length_um": 300, "fibre_to_lens_um": 200}}},
            r"^bench\.input_fibre\.fibre_to_lens_um=200\.0: must exceed focal_length_um=300",
        ),
        ({"thermal": {"bench": {"dissipation_W": 20}}}, r"^thermal\.bench\.dissipation_W=20\.0: the bench's heat is part of power\.payload_load_W \(15 W\)"),
    ],
)
def test_bad_values_name_the_field_the_value_and_the_fix(data, message):
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict(data)


def test_bad_files(tmp_path):
    with pytest.raises(MissionError, match=r"not found: give the path of a YAML scenario"):
        load_scenario(tmp_path / "nope.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("source:\n  crystal: [1, 2\n")
    with pytest.raises(MissionError, match=r"not valid YAML at line \d+, column \d+"):
        load_scenario(broken)
    listy = tmp_path / "list.yaml"
    listy.write_text("- a\n- b\n")
    with pytest.raises(ScenarioError, match=r"must hold a YAML mapping"):
        load_scenario(listy)


# --- generated broken scenarios --------------------------------------------------------


def _numeric_fields(cls, prefix=()):
    """(path, bounds) of every numeric leaf of the schema, walking the dataclasses."""
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):
        tp = hints[f.name]
        path = prefix + (f.name,)
        if dataclasses.is_dataclass(tp):
            yield from _numeric_fields(tp, path)
            continue
        args = get_args(tp) if get_origin(tp) in (Union, __import__("types").UnionType) else (tp,)
        if any(a in (int, float) for a in args):
            yield path, f.metadata


def _sections(cls, prefix=()):
    hints = get_type_hints(cls)
    yield prefix
    for f in dataclasses.fields(cls):
        if dataclasses.is_dataclass(hints[f.name]):
            yield from _sections(hints[f.name], prefix + (f.name,))


NUMERIC = list(_numeric_fields(Scenario))
SECTIONS = list(_sections(Scenario))
BOUNDED = [(p, m) for p, m in NUMERIC if any(m.get(k) is not None for k in ("gt", "ge", "lt", "le"))]


def _set(data, path, value):
    node = data
    for key in path[:-1]:
        node = node.setdefault(key, {})
    node[path[-1]] = value


def _out_of_range(meta, draw):
    options = []
    if meta.get("gt") is not None:
        options.append(meta["gt"] - draw(st.floats(0, 1e3)))
    if meta.get("ge") is not None:
        options.append(meta["ge"] - draw(st.floats(1e-3, 1e3)))
    if meta.get("lt") is not None:
        options.append(meta["lt"] + draw(st.floats(0, 1e3)))
    if meta.get("le") is not None:
        options.append(meta["le"] + abs(meta["le"]) * 1e-3 + draw(st.floats(1e-3, 1e3)))
    return draw(st.sampled_from(options))


@st.composite
def broken_scenarios(draw):
    import copy

    data = copy.deepcopy(LEO)
    kind = draw(st.sampled_from(["unknown_key", "wrong_type", "out_of_range", "section_not_mapping", "top_level"]))
    if kind == "unknown_key":
        section = draw(st.sampled_from(SECTIONS))
        key = "x_" + draw(st.text("abcdefghijklmnopqrstuvwxyz_", min_size=1, max_size=12))
        node = data
        for k in section:
            node = node.setdefault(k, {})
        node[key] = draw(st.one_of(st.integers(), st.text(max_size=5), st.none()))
    elif kind == "wrong_type":
        path, _ = draw(st.sampled_from(NUMERIC))
        bad = draw(
            st.one_of(
                st.text("abcxyz!?", min_size=1, max_size=6),
                st.booleans(),
                st.lists(st.integers(), max_size=3),
                st.dictionaries(st.text("ab", min_size=1, max_size=2), st.integers(), max_size=2),
                st.just(float("nan")),
                st.just(float("inf")),
            )
        )
        _set(data, path, bad)
    elif kind == "out_of_range":
        path, meta = draw(st.sampled_from(BOUNDED))
        _set(data, path, _out_of_range(meta, draw))
    elif kind == "section_not_mapping":
        section = draw(st.sampled_from([s for s in SECTIONS if s]))
        _set(data, section, draw(st.one_of(st.integers(), st.text(min_size=1, max_size=4), st.lists(st.integers(), min_size=1, max_size=2))))
    else:
        data = draw(st.one_of(st.lists(st.integers(), min_size=1), st.integers(), st.text(min_size=1)))
    return kind, data


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(broken_scenarios())
def test_generated_broken_scenarios_all_raise_scenario_error(case):
    kind, data = case
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    line = str(info.value)
    assert "\n" not in line and ":" in line  # one line: "<path>=<value>: <what is accepted>"


def test_the_scenario_reference_documents_every_field():
    reference = (ROOT / "docs" / "scenario-reference.md").read_text()
    missing = [d.path for d in describe(Scenario) if f"`{d.path}`" not in reference]
    assert not missing, f"docs/scenario-reference.md lacks: {missing} (regenerate: python -m mission.scenario --update-readme docs/scenario-reference.md)"
