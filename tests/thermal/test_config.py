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


def test_negative_mass_is_rejected():
    match = r"^thermal\.oven\.mass_kg=-0\.075: must be > 0"
    with pytest.raises(ScenarioError, match=match):
        parse(ThermalConfig, {"oven": {"mass_kg": -0.075}}, "thermal")


def test_unknown_material_names_the_choices():
    with pytest.raises(ScenarioError, match=r"^thermal\.structure\.material='unobtainium'.*aluminium_6061"):
        parse(ThermalConfig, {"structure": {"material": "unobtainium"}}, "thermal")


def test_heat_capacities_follow_mass_and_material():
    """C = m c_p with c_p from the cited tables: 70 kg Al 6061 x 896, 4.5 kg Al x 896, 75 g Cu x 385."""
    cfg = parse(ThermalConfig, None, "thermal")
    assert cfg.structure.heat_capacity_J_per_K == pytest.approx(70 * 896.0, abs=1.0)
    assert cfg.bench.heat_capacity_J_per_K == pytest.approx(4.5 * 896.0, abs=1.0)
    assert cfg.oven.heat_capacity_J_per_K == pytest.approx(0.075 * 385.0, abs=0.01)
    ti = parse(ThermalConfig, {"bench": {"material": "titanium_ti6al4v"}}, "thermal")
    assert ti.bench.heat_capacity_J_per_K == pytest.approx(4.5 * 526.3, abs=1.0)


def test_areas_follow_the_box():
    """A 0.8-m cube, a third of each face bare: 6 x 0.64 x 0.33 = 1.267 m^2 radiating."""
    cfg = parse(ThermalConfig, None, "thermal")
    assert cfg.structure.area_m2 == pytest.approx(6 * 0.64 * 0.33, abs=1e-9)
    slab = parse(ThermalConfig, {"structure": {"size_m": [1.0, 0.5, 0.2], "radiator_fraction": [1, 0, 0, 0, 0, 1]}}, "thermal")
    assert slab.structure.face_areas_m2 == pytest.approx((0.1, 0.0, 0.0, 0.0, 0.0, 0.5))
    assert slab.structure.area_m2 == pytest.approx(0.6)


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
        parse(ThermalConfig, {"oven": {"proportional_gain_W_per_K": 0, "integral_gain_W_per_K_s": 0}}, "thermal")


def test_unknown_key_suggests_the_field():
    with pytest.raises(ScenarioError, match=r"thermal\.oven\.setpoint=.*did you mean 'setpoint_C'"):
        parse(ThermalConfig, {"oven": {"setpoint": 28}}, "thermal")
