"""Use `mission` from Python: a scenario changed in code, a short mission and a small benchmark as DataFrames.

Run it from the checkout as ``python examples/notebook_api.py`` (a few seconds on 2 cores); each step is a notebook cell.
"""

import pandas as pd

import mission

# 1. A scenario: the shipped leo file, one day long instead of five (changed in code).
#    Every change is validated like the YAML (a typo gets one line naming the field and the fix).
scenario = mission.load_scenario("scenarios/leo.yaml").replace(**{"mission.orbits": 15})

# 2. A mission: every controller flies the same orbit, temperatures and vibrations.
result = mission.simulate(scenario, controllers=["ha", "model"])
print(result.summary[["controller", "recalibrations", "uptime", "alignment_auc", "alignment_energy_Wh"]].to_string(index=False))

# Each controller's timeline is indexed by UTC time: slice it like any time series.
ha = result.timeline_of("ha")
first_hours = ha.loc[: result.start_utc + pd.Timedelta("6h")]
print(
    f"{len(first_hours)} samples in the first 6 h; lowest pair rate {first_hours.pair_rate_rel.min():.2f} of nominal, "
    f"mean oven temperature {first_hours.oven_C.mean():.2f} C"
)
print(result.recalibrations.groupby("controller").time_to_align_s.median().round(1).to_string())
print(result.passes[["station", "rise_utc", "duration_s", "max_elevation_deg"]].head().to_string(index=False))

# 3. The paper's alignment experiment on the same scenario: the AUC per controller.
bench = mission.benchmark(scenario, controllers=["oracle", "ha"], trials=8)
print(bench.auc[["controller", "trials", "auc", "median_time_to_align_s"]].to_string(index=False))
