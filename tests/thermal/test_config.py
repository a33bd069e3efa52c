"""Thermal scenario section: defaults parse, bad values name their dotted path."""

import pytest

from mission.errors import ScenarioError
from mission.schema import parse
from mission.thermal import ThermalConfig


def test_defaults_parse():
    cfg = parse(ThermalConfig, None, "thermal")
    assert cfg.oven.setpoint_C == 28.0
    assert cfg.bench.expansion_um_per_K == (0.4, 0.4, 1.2)
    assert cfg.environment.solar_constant_W_per_m2 == 1361.0


def test_emissivity_above_one_is_rejected():
    match = r"^thermal\.structure\.emissivity=1\.5: must be > 0 and <= 1"
    with pytest.raises(ScenarioError, match=match):
        parse(ThermalConfig, {"structure": {"emissivity": 1.5}}, "thermal")


def test_negative_heat_capacity_is_rejected():
    match = r"^thermal\.oven\.heat_capacity_J_per_K=-30\.0: must be > 0"
    with pytest.raises(ScenarioError, match=match):
        parse(ThermalConfig, {"oven": {"heat_capacity_J_per_K": -30}}, "thermal")


def test_below_absolute_zero_is_rejected():
    match = r"^thermal\.initial\.bench_C=-300\.0: must be > -273\.15"
    with pytest.raises(ScenarioError, match=match):
        parse(ThermalConfig, {"initial": {"bench_C": -300}}, "thermal")


def test_expansion_needs_three_axes():
    with pytest.raises(ScenarioError, match=r"^thermal\.bench\.expansion_um_per_K=\[0\.4, 0\.4\]"):
        parse(ThermalConfig, {"bench": {"expansion_um_per_K": [0.4, 0.4]}}, "thermal")


def test_controller_that_never_heats_is_rejected():
    match = r"^thermal\.oven\.proportional_gain_W_per_K=0\.0: .*never turns on"
    with pytest.raises(ScenarioError, match=match):
        parse(ThermalConfig,
              {"oven": {"proportional_gain_W_per_K": 0, "integral_gain_W_per_K_s": 0}}, "thermal")


def test_unknown_key_suggests_the_field():
    with pytest.raises(ScenarioError, match=r"thermal\.oven\.setpoint=.*did you mean 'setpoint_C'"):
        parse(ThermalConfig, {"oven": {"setpoint": 28}}, "thermal")
