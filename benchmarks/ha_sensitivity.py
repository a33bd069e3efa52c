"""How much the HA's AUC owes to the free parameters that were set to land it near the paper's 0.70.

    python benchmarks/ha_sensitivity.py [--trials 500] [--workers 2] [--gates 10,31,60] [--speeds 25,50,100]

The paper gives neither the HA's minimum measurement time nor the stage speed. This runs the
HA on the same start points for each minimum gate (axial and radial alike; the paper's SAC
step t_step = 31 s is the default) and each stage speed (leo: 50 um/s), everything else at the
scenario's values (the time limits stay 60 s, so a 60 s minimum gate leaves no time to count
on after an inconclusive look), for the paper's fixed source and the drifting one, and prints
the AUC, then A(30 min) and the 90th-percentile alignment time (inf: > 10 % never aligned).

``--one-factor`` prints instead the one-at-a-time table of ``design/heuristic.md`` (each row
changes one setting of the drifting case; 200 trials there).
"""

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from alignment import case_scenario

from mission.experiment import auc_table, run_benchmark
from mission.scenario import load_scenario


def variant(scenario, gate_s, speed):
    ha = dataclasses.replace(scenario.controllers.ha, axial_min_gate_s=gate_s, radial_min_gate_s=gate_s)
    stage = dataclasses.replace(scenario.bench.stage, speed_um_per_s=speed)
    return dataclasses.replace(scenario, controllers=dataclasses.replace(scenario.controllers, ha=ha), bench=dataclasses.replace(scenario.bench, stage=stage))


def _ha(scenario, **kw):
    return dataclasses.replace(scenario, controllers=dataclasses.replace(scenario.controllers, ha=dataclasses.replace(scenario.controllers.ha, **kw)))


def _start(scenario, **kw):
    return dataclasses.replace(scenario, benchmark=dataclasses.replace(scenario.benchmark, start=dataclasses.replace(scenario.benchmark.start, **kw)))


def one_factor(base):
    """``(label, scenario)`` for each row of the one-at-a-time table."""
    rows = [("defaults", base)]
    rows += [(f"stage {v:g} um/s", variant(base, 31.0, v)) for v in (10.0, 20.0, 100.0)]
    rows += [(f"min gates {g:g} s", variant(base, g, 50.0)) for g in (20.0, 40.0)]
    rows += [(f"min gates 0 (count-until only) at {v:g} um/s", variant(base, 0.0, v)) for v in (50.0, 5.0)]
    rows += [(f"radial step {r:g} um", _ha(base, radial_step_um=r)) for r in (8.0, 16.0, 20.0)]
    rows += [("axial step 400 um", _ha(base, axial_step_um=400.0)), ("worse_to_back 3", _ha(base, worse_to_back=3))]
    rows += [(f"start_lateral_max {r:g} um", _start(base, start_lateral_max_um=r)) for r in (30.0, 50.0)]
    rows += [(f"fixed source, start_lateral_max {r:g} um", _start(case_scenario(base, "fixed"), start_lateral_max_um=r)) for r in (40.0, 50.0, 60.0)]
    rows += [("optimum_axial_max 1000 um", _start(base, optimum_axial_max_um=1000.0))]
    return rows


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="scenarios/leo.yaml")
    ap.add_argument("--trials", type=int, default=500)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--gates", default="10,31,60", help="minimum gates [s]")
    ap.add_argument("--speeds", default="25,50,100", help="stage speeds [um/s]")
    ap.add_argument("--cases", default="fixed,drifting")
    ap.add_argument("--one-factor", action="store_true", help="the one-at-a-time table instead")
    a = ap.parse_args()
    base = load_scenario(a.scenario)
    seed = base.seed if a.seed is None else a.seed
    gates = [float(g) for g in a.gates.split(",")]
    speeds = [float(v) for v in a.speeds.split(",")]
    t0 = time.perf_counter()
    if a.one_factor:
        rows = []
        for label, sc in one_factor(base):
            table = run_benchmark(sc, ["ha"], a.trials, seed, workers=a.workers, progress=False)
            row = auc_table(table, sc.benchmark.time_limit_s).iloc[0]
            rows.append({"change": label, "auc": row.auc, "A60": row.aligned_fraction, "p90_min": row.p90_time_to_align_s / 60})
        print(f"== HA, one setting at a time (drifting case unless said), {a.trials} trials, seed {seed} ==")
        print(pd.DataFrame(rows).to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        print(f"\n{time.perf_counter() - t0:.1f} s wall with {a.workers} workers")
        sys.exit(0)
    for case in a.cases.split(","):
        rows = []
        for gate in gates:
            for speed in speeds:
                sc = variant(case_scenario(base, case), gate, speed)
                table = run_benchmark(sc, ["ha"], a.trials, seed, workers=a.workers, progress=False)
                row = auc_table(table, sc.benchmark.time_limit_s).iloc[0]
                t = table.time_to_align_s
                rows.append(
                    {
                        "gate_s": gate,
                        "speed_um_per_s": speed,
                        "auc": row.auc,
                        "A30": float((t <= 1800).mean()),
                        "A60": row.aligned_fraction,
                        "p90_min": row.p90_time_to_align_s / 60,
                    }
                )
        df = pd.DataFrame(rows)
        print(f"\n== HA, {case} source, {a.trials} trials, seed {seed} ==")
        for col, fmt in (("auc", "{:.3f}"), ("A30", "{:.3f}"), ("p90_min", "{:.1f}")):
            grid = df.pivot(index="gate_s", columns="speed_um_per_s", values=col)
            grid.index = [f"min gate {g:g} s" for g in grid.index]
            grid.columns = [f"{v:g} um/s" for v in grid.columns]
            print(f"-- {col} --")
            print(grid.to_string(float_format=lambda v, f=fmt: f.format(v)))
    print(f"\n{time.perf_counter() - t0:.1f} s wall with {a.workers} workers")
