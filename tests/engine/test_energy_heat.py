"""Energy closes as heat: over a simulated day every joule the power system delivers is
dissipated in a named thermal node (bench, oven, structure), to 1e-6 relative."""

import numpy as np
import pytest
import simpy

from mission.controllers import make_controller
from mission.engine import orbit_for
from mission.engine.alignment import Recalibrator
from mission.engine.satellite import Satellite
from mission.scenario import load_scenario, scenario_from_dict
from mission.source.model import SourceModel

SMOKE = load_scenario("scenarios/smoke.yaml")
DAY_ORBITS = 15
ORBIT = orbit_for(SMOKE, DAY_ORBITS)
STARVED = scenario_from_dict(
    {  # a battery that runs empty in eclipse: unserved load, shed heater
        "seed": 7,
        "mission": {"orbits": DAY_ORBITS, "controllers": ["oracle"]},
        "power": {"capacity_Wh": 25, "initial_soc": 0.5, "min_soc": 0.2, "array_area_m2": 0.3},
    }
)


def fly(scenario):
    """One day of the satellite with the oracle controller; the satellite at the end."""
    env = simpy.Environment()
    model = SourceModel.from_config(scenario.source, scenario.bench)
    duration_s = DAY_ORBITS * ORBIT.period_s
    sat = Satellite(env, scenario, ORBIT, model, 1, duration_s)
    Recalibrator(sat, make_controller("oracle", scenario), np.random.default_rng(2))
    env.run(until=duration_s)
    sat.sync(duration_s)  # the last steps (the engine takes them lazily; run_mission does this too)
    return sat


@pytest.mark.parametrize("scenario", [SMOKE, STARVED], ids=["nominal", "starved"])
def test_electrical_energy_delivered_is_heat_deposited(scenario):
    sat = fly(scenario)
    led = sat.power.battery.ledger
    # What the bus received (power.py's ledger): served loads plus the battery's losses.
    delivered_J = (led.served_Wh + led.charge_loss_Wh + led.discharge_loss_Wh) * 3600.0
    heat = sat.thermal.dissipated_J  # what the thermal integrator was given, per node
    assert sum(heat.values()) + sat.power.heat_owed_J == pytest.approx(delivered_J, rel=1e-6)
    assert led.charge_loss_Wh > 0 and led.discharge_loss_Wh > 0
    if scenario is STARVED:
        assert led.deficit_Wh > 0  # the unserved load is not dissipated
    else:
        # Named nodes: the heater heats the oven, the bench gets its payload share and the
        # stage drivers' window energy, the rest is the structure's.
        assert led.deficit_Wh == 0
        assert heat["oven"] == pytest.approx(sat.recorder.energy["heater_Wh"] * 3600.0, rel=1e-9)
        bench_payload_J = scenario.thermal.bench.dissipation_W * sat.duration_s
        alignment_J = sat.recorder.energy["alignment_Wh"] * 3600.0
        assert alignment_J > 100.0  # the oracle did align: the window heat is in the test
        assert heat["bench"] == pytest.approx(bench_payload_J + alignment_J, rel=1e-9)
