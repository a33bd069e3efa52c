"""A 30-day continuous leo mission per controller: the optimum stays inside the stage's travel, temperatures and charge stay periodic.

    python benchmarks/mission_30day.py [--scenario scenarios/leo.yaml] [--days 30] [--controllers ha,sac,model,spsa,oracle]
                                       [--workers 2] [--seed S]

Each controller flies one continuous mission (``run_mission``: thermal, power, alignment and
the mount's disturbances carried from start to end, no restart) of ``--days`` days, one
process per controller. Printed per controller, from the run's own timeline (60 s samples):

* the optimum's excursion: the largest lateral radius and the axial range of its offset
  against the stage's travel (``r_max_um``; ``z_min_um - Z0`` .. ``z_max_um - Z0``), the time
  it rested on an end stop, and the spread of its offset against the analytic stationary
  spread of the mount (:func:`mission.disturbances.stationary_sigma_um`; the thermal part
  is included in the measured one);
* periodicity: the orbit-mean bench and oven temperatures and the orbit-minimum state of
  charge, averaged over day 2 and over the last day (day 1 is the start-up transient), and
  their difference, which a mission that runs away (a battery draining, a bench warming)
  would show growing with the run;
* the mission's figures: recalibrations, modified AUC, uptime, wall time.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]


def _fly(scenario_path: str, controller: str, days: float, seed: int | None) -> dict:
    from mission.disturbances import stationary_sigma_um
    from mission.engine import orbit_for, run_mission
    from mission.scenario import load_scenario

    scenario = load_scenario(scenario_path)
    t0 = time.perf_counter()
    orbit = orbit_for(scenario, days * 86400.0 / _period(scenario))
    orbits = days * 86400.0 / orbit.period_s
    res = run_mission(scenario, controller, seed=seed, orbits=orbits, orbit=orbit)
    wall = time.perf_counter() - t0
    tl = pd.DataFrame(res.timeline)
    stage = scenario.bench.stage
    from mission.source.model import SourceModel

    z0 = SourceModel.from_config(scenario.source, scenario.bench).bench(scenario.thermal.oven.setpoint_C).z0_um
    r = np.hypot(tl.optimum_dx_um, tl.optimum_dy_um)
    exits_per_day = len(orbit.eclipses) / (orbit.t_s[-1] / 86400.0)
    sigma = stationary_sigma_um(scenario.disturbances, exits_per_day)
    tl["orbit"] = (tl.time_s // orbit.period_s).astype(int)
    tl["day"] = (tl.time_s // 86400.0).astype(int)
    per_orbit = tl.groupby("orbit").agg(day=("day", "first"), bench_C=("bench_C", "mean"), oven_C=("oven_C", "mean"), soc_min=("state_of_charge", "min"))
    day2 = per_orbit[per_orbit.day == 1].mean()
    last = per_orbit[per_orbit.day == int(days) - 1].mean()
    s = res.summary
    return {
        "controller": controller,
        "days": days,
        "orbits": orbits,
        "wall_s": wall,
        "z0_um": z0,
        "r_max_um": stage.r_max_um,
        "z_lo_um": stage.z_min_um - z0,
        "z_hi_um": stage.z_max_um - z0,
        "max_r_um": float(r.max()),
        "min_dz_um": float(tl.optimum_dz_um.min()),
        "max_dz_um": float(tl.optimum_dz_um.max()),
        "held_s": s["travel_held_s"],
        "std_dx_um": float(tl.optimum_dx_um.std()),
        "std_dz_um": float(tl.optimum_dz_um.std()),
        "sigma_lat_um": float(sigma[0]),
        "sigma_ax_um": float(sigma[2]),
        "bench_day2_C": day2.bench_C,
        "bench_last_C": last.bench_C,
        "oven_day2_C": day2.oven_C,
        "oven_last_C": last.oven_C,
        "soc_day2": day2.soc_min,
        "soc_last": last.soc_min,
        "soc_min": s["min_state_of_charge"],
        "recalibrations": s["recalibrations"],
        "alignment_auc": s["alignment_auc"],
        "uptime": s["uptime"],
        "vibration_events": s["vibration_events"],
    }


def _period(scenario) -> float:
    from mission.engine import orbit_period_s

    return orbit_period_s(scenario.orbit)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "scenarios" / "leo.yaml"))
    parser.add_argument("--days", type=float, default=30.0)
    parser.add_argument("--controllers", default="ha,sac,model,spsa,oracle")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=None, help="default: the scenario's")
    args = parser.parse_args()
    names = [c for c in args.controllers.split(",") if c]
    from mission.controllers.sac import SHIPPED_POLICIES

    if "sac" in names and not (SHIPPED_POLICIES / "sac_leo.safetensors").is_file():
        names.remove("sac")
        print("note: the shipped sac_leo.safetensors is missing: sac left out")
    t0 = time.perf_counter()
    with cf.ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_fly, [args.scenario] * len(names), names, [args.days] * len(names), [args.seed] * len(names)))
    first = rows[0]
    print(
        f"{Path(args.scenario).name}: {args.days:g} days ({first['orbits']:.1f} orbits) continuous, seed "
        f"{args.seed if args.seed is not None else 'of the scenario'}; {time.perf_counter() - t0:.0f} s wall on "
        f"{args.workers} workers"
    )
    print(
        f"stage travel around the optimum Z0 = {first['z0_um']:.0f} um: lateral r <= {first['r_max_um']:.0f} um, "
        f"axial {first['z_lo_um']:+.0f} .. {first['z_hi_um']:+.0f} um; mount's stationary spread (analytic): "
        f"{first['sigma_lat_um']:.1f} um lateral, {first['sigma_ax_um']:.0f} um axial"
    )
    print()
    print("optimum's excursion (timeline, 60 s samples)")
    print(f"{'controller':>10} {'max r':>8} {'dz min':>8} {'dz max':>8} {'held':>6} {'std dx':>7} {'std dz':>7}  inside")
    for r in rows:
        inside = r["max_r_um"] <= r["r_max_um"] and r["z_lo_um"] <= r["min_dz_um"] and r["max_dz_um"] <= r["z_hi_um"]
        print(
            f"{r['controller']:>10} {r['max_r_um']:7.1f}µ {r['min_dz_um']:+7.0f}µ {r['max_dz_um']:+7.0f}µ "
            f"{r['held_s']:5.0f}s {r['std_dx_um']:6.1f}µ {r['std_dz_um']:6.0f}µ  {'yes' if inside and r['held_s'] == 0 else 'NO'}"
        )
    print()
    last = int(args.days)
    print(f"periodicity: orbit means over day 2 -> day {last} (difference)")
    print(f"{'controller':>10} {'bench [C]':>24} {'oven [C]':>24} {'orbit-min charge':>26} {'min charge':>10}")
    for r in rows:
        print(
            f"{r['controller']:>10} {r['bench_day2_C']:7.2f} -> {r['bench_last_C']:6.2f} ({r['bench_last_C'] - r['bench_day2_C']:+.2f})"
            f" {r['oven_day2_C']:7.3f} -> {r['oven_last_C']:6.3f} ({r['oven_last_C'] - r['oven_day2_C']:+.3f})"
            f" {r['soc_day2']:8.3f} -> {r['soc_last']:6.3f} ({r['soc_last'] - r['soc_day2']:+.3f}) {r['soc_min']:10.3f}"
        )
    print()
    print(f"{'controller':>10} {'recal':>6} {'AUC':>6} {'uptime':>7} {'events':>7} {'wall':>7}")
    for r in rows:
        print(f"{r['controller']:>10} {r['recalibrations']:6d} {r['alignment_auc']:6.3f} {r['uptime']:7.3f} {r['vibration_events']:7d} {r['wall_s']:6.0f}s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
