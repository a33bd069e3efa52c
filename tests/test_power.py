"""Power bookkeeping: state of charge in [0, 1], a ledger that closes, analytic charge and
discharge times, and the power section's validation."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mission.errors import ScenarioError
from mission.power import Battery, PowerConfig, load_W, node_dissipation_W, solar_power_W
from mission.schema import parse

one_milliwatt_hour = 1e-3
one_step_s = 30.0

PERIOD_S = 94.5 * 60
ECLIPSE_S = 35 * 60


def config(**fields) -> PowerConfig:
    return parse(PowerConfig, fields, "power")


@given(
    capacity_Wh=st.floats(1.0, 1000.0),
    soc=st.floats(0.0, 1.0),
    eta_c=st.floats(0.5, 1.0),
    eta_d=st.floats(0.5, 1.0),
    steps=st.lists(st.tuples(st.floats(0.0, 3600.0), st.floats(0.0, 2000.0), st.floats(0.0, 2000.0)), min_size=1, max_size=60),
)
def test_soc_stays_in_bounds_and_the_ledger_closes(capacity_Wh, soc, eta_c, eta_d, steps):
    battery = Battery(capacity_Wh, soc, 0.2, eta_c, eta_d)
    start_Wh = battery.energy_Wh
    for dt_s, gen_W, load in steps:
        new_soc, deficit_Wh = battery.step(dt_s, gen_W, load)
        assert 0.0 <= new_soc <= 1.0
        assert 0.0 <= deficit_Wh <= load * dt_s / 3600.0 + 1e-9
    led = battery.ledger
    scale = led.generated_Wh + led.demanded_Wh + capacity_Wh
    assert abs(led.residual_Wh()) <= 1e-9 * scale
    assert battery.energy_Wh - start_Wh == pytest.approx(led.stored_Wh, abs=1e-9 * scale)
    assert led.served_Wh + led.deficit_Wh == pytest.approx(led.demanded_Wh, abs=1e-9 * scale)


def _run(battery: Battery, dt_s: np.ndarray, generation_W: np.ndarray, load: float) -> dict[str, np.ndarray]:
    """Step the battery as the engine does, one (dt, generation, load) at a time: the soc and deficit after each."""
    steps = [battery.step(float(dt), float(g), load) for dt, g in zip(dt_s, generation_W, strict=True)]
    return {"soc": np.array([s for s, _ in steps]), "deficit_Wh": np.array([d for _, d in steps])}


def test_power_starved_battery_hits_min_soc_on_time():
    # No array: the 65-W platform + payload drains 0.9 -> 0.3 of 200 Wh through a 0.95
    # discharge efficiency in (0.6 * 200 * 0.95 / 65) h = 1.7538 h = 6314 s.
    cfg = config(array_area_m2=0.0)
    battery = Battery.from_config(cfg)
    gen = solar_power_W(1.0, cfg)
    assert gen == 0.0
    t_s = 0.0
    while battery.soc > cfg.min_soc:
        battery.step(one_step_s, gen, load_W(cfg))
        t_s += one_step_s
    expected_s = (0.9 - 0.3) * 200.0 * 0.95 / 65.0 * 3600.0
    assert expected_s == pytest.approx(6313.85, abs=0.01)
    assert abs(t_s - expected_s) <= one_step_s
    # The floor is a budget, not a wall: the load keeps draining, down to empty, then a deficit.
    out = _run(battery, np.full(400, one_step_s), np.zeros(400), load_W(cfg))
    assert out["soc"][-1] == 0.0
    assert out["deficit_Wh"][-1] == pytest.approx(65.0 * one_step_s / 3600.0, abs=1e-12)


def test_charging_at_known_power():
    # 100 W for an hour into an empty 200-Wh battery at 0.95: soc = 95 / 200.
    battery = Battery(200.0, 0.0, charge_efficiency=0.95)
    soc, deficit = battery.step(3600.0, 100.0, 0.0)
    assert soc == pytest.approx(0.475, abs=1e-12)
    assert deficit == 0.0
    assert battery.ledger.charge_loss_Wh == pytest.approx(5.0, abs=one_milliwatt_hour)


def test_full_battery_shunts_the_surplus():
    battery = Battery(100.0, 1.0)
    soc, _ = battery.step(3600.0, 150.0, 50.0)
    assert soc == 1.0
    assert battery.ledger.shunted_Wh == pytest.approx(100.0, abs=one_milliwatt_hour)
    assert battery.ledger.residual_Wh() == pytest.approx(0.0, abs=1e-9)


def test_default_budget_is_positive_over_an_orbit():
    cfg = config()
    battery = Battery.from_config(cfg)
    t = np.arange(0.0, 5 * PERIOD_S, one_step_s)
    sunlit = (np.mod(t, PERIOD_S) < PERIOD_S - ECLIPSE_S).astype(float)
    out = _run(battery, np.full(t.size, one_step_s), solar_power_W(sunlit, cfg), load_W(cfg, heater_W=0.7))
    assert out["soc"].min() > cfg.min_soc
    assert np.all(out["deficit_Wh"] == 0.0)
    # The 117-W surplus fills the battery before the first eclipse, which then takes
    # 65.7 W * 35 min / 0.95 / 200 Wh = 20.2 % (the LEO design depth of discharge).
    first_orbit = out["soc"][: int(round(PERIOD_S / one_step_s))]
    assert first_orbit.max() == 1.0
    eclipse_drop = 65.7 * (ECLIPSE_S / 3600.0) / 0.95 / 200.0
    assert eclipse_drop == pytest.approx(0.2017, abs=1e-4)
    assert 1.0 - first_orbit.min() == pytest.approx(eclipse_drop, abs=1e-9)


def test_solar_power_scales_with_sunlit_fraction():
    cfg = config()
    assert cfg.array_power_sunlit_W == pytest.approx(1361.0 * 0.6 * 0.28 * 0.8)
    np.testing.assert_allclose(solar_power_W(np.array([0.0, 0.5, 1.0]), cfg), [0.0, 0.5 * cfg.array_power_sunlit_W, cfg.array_power_sunlit_W])


def test_loads_add_up():
    cfg = config()
    assert load_W(cfg) == 65.0
    assert load_W(cfg, heater_W=1.0, aligning=True) == 76.0
    assert load_W(cfg, payload_on=False) == 50.0


def test_negative_capacity_is_rejected():
    with pytest.raises(ScenarioError, match=r"^power\.capacity_Wh=-10\.0: must be > 0"):
        config(capacity_Wh=-10)


def test_initial_soc_above_one_is_rejected():
    with pytest.raises(ScenarioError, match=r"^power\.initial_soc=2\.0: must be >= 0 and <= 1"):
        config(initial_soc=2)


def test_min_soc_at_or_above_initial_soc_is_accepted():
    # A run may start depleted; the scheduler then waits for the array (PowerConfig docstring).
    cfg = config(initial_soc=0.2, min_soc=0.3)
    assert Battery.from_config(cfg).soc < cfg.min_soc


def test_battery_rejects_bad_arguments():
    with pytest.raises(ValueError, match="capacity_Wh must be > 0"):
        Battery(0.0)
    with pytest.raises(ValueError, match="must be >= 0"):
        Battery(100.0).step(30.0, -1.0, 0.0)


@pytest.mark.parametrize("payload_on", [True, False])
@pytest.mark.parametrize("alignment_W", [0.0, 10.0])
def test_every_load_but_the_heater_is_heat_in_the_structure_or_on_the_bench(payload_on, alignment_W):
    cfg = config()
    structure_W, bench_W = node_dissipation_W(cfg, 3.0, alignment_W, payload_on)
    # Energy: the two nodes get exactly the load the battery serves (heater excluded, it heats the oven).
    assert structure_W + bench_W == pytest.approx(load_W(cfg, 0.0, payload_on) + alignment_W, rel=1e-12)
    # Place: the drivers and the payload's bench share on the bench, the platform in the structure.
    assert bench_W == pytest.approx((3.0 if payload_on else 0.0) + alignment_W)
    assert structure_W >= cfg.base_load_W


def test_array_output_scales_with_cosine_and_the_suns_distance():
    cfg = config()
    assert solar_power_W(1.0, cfg, 0.5, 1.0342) == pytest.approx(cfg.array_power_sunlit_W * 0.5 * 1.0342, rel=1e-15)
    out = solar_power_W(np.array([1.0, 0.5, 0.0]), cfg, np.array([1.0, 0.8, 1.0]), 0.967)
    np.testing.assert_allclose(out, cfg.array_power_sunlit_W * 0.967 * np.array([1.0, 0.4, 0.0]), rtol=1e-15)
    assert solar_power_W(1.0, cfg, -0.2) == 0.0  # the Sun behind the array


def test_array_over_a_year_of_leo_follows_the_ephemeris():
    """The annual cycle of a year of leo's array output: (1 AU / r)^2 from DE421 along the track,
    against the Earth's Keplerian orbit, e = 0.0167086 (Simon et al., A&A 282, 663 (1994)):
    +3.43 % at perihelion (early January), -3.26 % at aphelion (early July)."""
    from datetime import datetime, timedelta

    from mission.orbit.attitude import array_cosine, body_axes, sun_distance_factor, sun_in_body
    from mission.orbit.track import compute_track
    from mission.scenario import load_scenario

    sc = load_scenario("scenarios/leo.yaml")
    tr = compute_track(sc.orbit, (), 365.25 * 86400.0, 3 * 3600.0)
    axes = body_axes(tr.position_m, tr.velocity_m_s, tr.sun_position_m, sc.orbit.attitude)
    cos = array_cosine(sun_in_body(axes, tr.position_m, tr.sun_position_m), sc.power.array.pointing, sc.power.array.normal_body)
    d = sun_distance_factor(tr.position_m, tr.sun_position_m)
    lit = tr.sunlit_fraction > 0.999
    out = solar_power_W(tr.sunlit_fraction[lit], sc.power, cos[lit], d[lit])
    factor = out / (sc.power.array_power_sunlit_W * cos[lit])  # what the output carries beyond its cosine
    e = 0.0167086
    assert factor.max() == pytest.approx(1 / (1 - e) ** 2, abs=5e-4)
    assert factor.min() == pytest.approx(1 / (1 + e) ** 2, abs=5e-4)
    start = datetime.fromisoformat(tr.start_utc.replace("Z", "+00:00"))
    t_lit = tr.t_s[lit]
    peri = start + timedelta(seconds=float(t_lit[np.argmax(factor)]))
    aph = start + timedelta(seconds=float(t_lit[np.argmin(factor)]))
    assert (peri.month, aph.month) == (1, 7) and peri.day <= 6 and aph.day <= 7
