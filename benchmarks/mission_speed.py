"""Mission engine speed: simulated time per wall-clock second, per controller.

    python benchmarks/mission_speed.py [--scenario scenarios/leo.yaml] [--orbits 15] [--controllers ha,sac]

Issue target: one simulated day of leo.yaml with HA and SAC in <= 30 s on 2 cores.
"""

import argparse
import time

from mission.engine import orbit_for, run_mission
from mission.scenario import load_scenario

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="scenarios/leo.yaml")
    ap.add_argument("--orbits", type=float, default=15)
    ap.add_argument("--controllers", default="ha,sac,oracle")
    a = ap.parse_args()
    sc = load_scenario(a.scenario)
    t0 = time.perf_counter()
    orbit = orbit_for(sc, a.orbits)
    t_orbit = time.perf_counter() - t0
    days = a.orbits * orbit.period_s / 86400
    print(f"orbit propagation: {t_orbit:.2f} s for {days:.2f} simulated days")
    total = t_orbit
    for name in a.controllers.split(","):
        t1 = time.perf_counter()
        res = run_mission(sc, name, orbits=a.orbits, orbit=orbit)
        w = time.perf_counter() - t1
        total += w
        print(
            f"{name:7s} {w:6.2f} s wall = {days / w:6.2f} simulated days per second "
            f"(uptime {res.summary['uptime']:.3f}, {res.summary['recalibrations']} recalibrations)"
        )
    print(f"total {total:.1f} s for {a.orbits:g} orbits x {len(a.controllers.split(','))} controllers")
