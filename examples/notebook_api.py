"""Use `mission` from Python: a scenario changed in code, a short mission and a small benchmark as DataFrames.

Run it as ``python examples/notebook_api.py`` (a few seconds on 2 cores); each step is a notebook cell.
"""

import pandas as pd

import mission

# 1. A scenario: the shipped file, with the oven set point and the mission length changed in code.
#    Every change is validated like the YAML (a typo gets one line naming the field and the fix).
scenario = mission.load_scenario("scenarios/smoke.yaml").replace(**{
    "thermal.oven.setpoint_C": 29.0,
    "mission.orbits": 2,
})

# 2. A mission: every controller flies the same orbit, temperatures and vibrations.
result = mission.simulate(scenario, controllers=["ha", "oracle"])
print(result.summary[["controller", "recalibrations", "uptime", "alignment_energy_Wh"]].to_string(index=False))

# The timeline is indexed by UTC time: slice it like any time series.
first_hour = result.timeline[result.timeline.controller == "ha"].loc[: result.start_utc + pd.Timedelta("1h")]
print(f"{len(first_hour)} samples in the first hour; mean oven temperature {first_hour.oven_C.mean():.2f} C")
print(result.passes[["station", "rise_utc", "duration_s", "max_elevation_deg"]].to_string(index=False))

# 3. The paper's alignment experiment on the same scenario: the AUC per controller.
bench = mission.benchmark(scenario, controllers=["oracle", "ha"], trials=8)
print(bench.auc[["controller", "trials", "auc", "median_time_to_align_s"]].to_string(index=False))
