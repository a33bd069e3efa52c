"""Every shipped scenario with every controller: the mission table of the README.

    python benchmarks/mission_scenarios.py [--controllers ha,sac,model,oracle] [--orbits 15]

One simulated day (15 orbits) per scenario; every controller flies the same orbit,
temperatures and vibrations (seed = the scenario's).
"""

import argparse
import time
from pathlib import Path

import pandas as pd

from mission.engine import orbit_for, run_mission
from mission.scenario import load_scenario

SCENARIOS = ["leo", "dawn_dusk", "iss_like", "power_starved", "vibration_heavy"]

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--controllers", default="ha,sac,model,oracle")
    ap.add_argument("--orbits", type=float, default=15)
    a = ap.parse_args()
    rows = []
    for name in SCENARIOS:
        sc = load_scenario(Path("scenarios") / f"{name}.yaml")
        orbit = orbit_for(sc, a.orbits)
        for c in a.controllers.split(","):
            t0 = time.perf_counter()
            s = run_mission(sc, c, orbits=a.orbits, orbit=orbit).summary
            s["wall_s"] = time.perf_counter() - t0
            rows.append(s)
    cols = ["scenario", "controller", "recalibrations", "alignment_auc", "median_time_to_align_s", "uptime", "pass_uptime",
            "alignment_energy_Wh", "heater_energy_Wh", "min_state_of_charge", "wall_s"]
    table = pd.DataFrame(rows)[cols]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for _, r in table.iterrows():
        print("| " + " | ".join(f"{v:.3g}" if isinstance(v, float) else str(v) for v in r) + " |")
