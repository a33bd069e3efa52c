"""The paper's experiment at full size: every controller on >= 500 start points.

    python benchmarks/alignment.py [--trials 500] [--workers 2] [--controllers oracle,ha,sac,model,spsa]

Prints the AUC table beside the paper's figures (RL 0.9119, HA 0.7042; Results, Fig. 1) and
the wall time (issue target: 500 trials of every controller in <= 2 minutes on 2 cores).
"""

import argparse
import time

from mission.experiment import auc_table, run_benchmark
from mission.scenario import load_scenario

PAPER = {"ha": 0.7042, "sac": 0.9119}

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="scenarios/leo.yaml")
    ap.add_argument("--trials", type=int, default=500)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--controllers", default="oracle,ha,sac,model,spsa")
    a = ap.parse_args()
    sc = load_scenario(a.scenario)
    names = a.controllers.split(",")
    t0 = time.perf_counter()
    table = run_benchmark(sc, names, a.trials, sc.seed if a.seed is None else a.seed, workers=a.workers, progress=False)
    wall = time.perf_counter() - t0
    auc = auc_table(table)
    auc["paper_auc"] = auc.controller.map(PAPER)
    oracle = auc.set_index("controller").auc.get("oracle")
    if oracle is not None:
        auc["gap_to_oracle"] = oracle - auc.auc
    print(auc.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
    for name, g in table.groupby("controller"):
        t = g.time_to_align_s
        print(f"{name:7s} A(10 min) = {(t <= 600).mean():.3f}   A(30 min) = {(t <= 1800).mean():.3f}")
    print(f"{a.trials} trials x {len(names)} controllers: {wall:.1f} s wall with {a.workers} workers")
