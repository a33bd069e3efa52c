"""The paper's experiment at full size: every controller on >= 500 start points, two cases.

    python benchmarks/alignment.py [--trials 500] [--workers 2] [--controllers oracle,ha,sac,model,spsa]
                                   [--cases fixed,drifting] [--out DIR]

* ``fixed``: the paper's case, the source fixed (the optimum at (0, 0, Z0) in every trial;
  ``benchmark.start.optimum_*_max_um = 0``); only the fibre's start varies.
* ``drifting``: the scenario's own start distribution (leo: the optimum displaced within
  20 um laterally and +/- 300 um axially, as thermal drift leaves it).

For each case: the AUC table beside the paper's figures (RL 0.9119, HA 0.7042; Results,
Fig. 1), A(10 min) and A(30 min), and the check of the oracle's bound: on how many trials a
controller was faster than the bound (it must be none), its smallest margin, and the same
against the bare rule's region (``sigma = 0``, no allowance for lucky readings). Then the
wall time (issue target: 500 trials of every controller in <= 2 minutes on 2 cores). With
``--out`` it writes ``trials_<case>.csv`` and ``roc_<case>.png`` there.
"""

import argparse
import time
from pathlib import Path

import numpy as np

from mission.controllers.drive import task_for
from mission.controllers.oracle import alignment_bound
from mission.experiment import auc_table, run_benchmark
from mission.experiment.trials import fixed_source
from mission.reporting.benchmark_report import plot_roc
from mission.scenario import load_scenario
from mission.source.model import SourceModel

PAPER = {"ha": 0.7042, "sac": 0.9119}


def case_scenario(scenario, case):
    return fixed_source(scenario) if case == "fixed" else scenario


def bare_bounds(scenario, table):
    """The bound with sigma = 0 (the region where the mean registered rate reaches the target), per trial."""
    model = SourceModel.from_config(scenario.source, scenario.bench)
    temp = model.benchmark_temperature_C(scenario.benchmark)
    out = {}
    for row in table[table.controller == table.controller.iloc[0]].itertuples():
        bench = model.bench(temp)
        bench.optimum_offset_um = (row.optimum_dx_um, row.optimum_dy_um, row.optimum_dz_um)
        bench.position = bench.stage.clip(row.start_r_um, row.start_theta_rad, row.start_z_um)
        out[row.trial] = alignment_bound(bench, task_for(bench, scenario.benchmark), sigma=0.0).time_s
    return out


def report(case, scenario, table, trials):
    auc = auc_table(table, scenario.benchmark.time_limit_s)
    auc["paper_auc"] = auc.controller.map(PAPER)
    oracle = auc.set_index("controller").auc.get("oracle")
    if oracle is not None:
        auc["gap_to_oracle"] = oracle - auc.auc
    t = table.pivot(index="trial", columns="controller", values="time_to_align_s")
    for name in auc.controller:
        auc.loc[auc.controller == name, "A10"] = float((t[name] <= 600).mean())
        auc.loc[auc.controller == name, "A30"] = float((t[name] <= 1800).mean())
    s = scenario.benchmark.start
    print(
        f"\n== {case}: optimum within {s.optimum_lateral_max_um:g} um laterally, +/- {s.optimum_axial_max_um:g} um "
        f"axially; fibre within {s.start_lateral_max_um:g} um, +/- {s.start_axial_max_um:g} um; {trials} trials =="
    )
    print(auc.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
    if "oracle" in t:
        bare = t.index.map(bare_bounds(scenario, table))
        print(
            f"oracle bound: median {t.oracle.median():.2f} s, p90 {t.oracle.quantile(0.9):.2f} s, "
            f"max {t.oracle.max():.2f} s (bare rule's region: median {np.median(bare):.2f} s)"
        )
        for name in t.columns.drop("oracle"):
            margin = (t[name] - t.oracle).dropna()
            bare_margin = (t[name] - np.asarray(bare)).dropna()
            print(
                f"  {name:6s} faster than the bound on {int((margin < 0).sum())} of {len(margin)} aligned trials "
                f"(smallest margin {margin.min():.3f} s); faster than the bare rule's bound on "
                f"{int((bare_margin < 0).sum())} (smallest {bare_margin.min():.3f} s)"
            )
    return auc


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="scenarios/leo.yaml")
    ap.add_argument("--trials", type=int, default=500)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--controllers", default="oracle,ha,sac,model,spsa")
    ap.add_argument("--cases", default="fixed,drifting", help="comma-separated: fixed (the paper's), drifting (the scenario's)")
    ap.add_argument("--out", default=None, help="folder for trials_<case>.csv and roc_<case>.png")
    a = ap.parse_args()
    base = load_scenario(a.scenario)
    names = a.controllers.split(",")
    seed = base.seed if a.seed is None else a.seed
    t_all = time.perf_counter()
    for case in a.cases.split(","):
        sc = case_scenario(base, case)
        t0 = time.perf_counter()
        table = run_benchmark(sc, names, a.trials, seed, workers=a.workers, progress=False)
        wall = time.perf_counter() - t0
        report(case, sc, table, a.trials)
        print(f"{a.trials} trials x {len(names)} controllers: {wall:.1f} s wall with {a.workers} workers")
        if a.out:
            out = Path(a.out)
            out.mkdir(parents=True, exist_ok=True)
            table.to_csv(out / f"trials_{case}.csv", index=False)
            plot_roc(table, out / f"roc_{case}.png", sc.benchmark.time_limit_s, title=f"Modified ROC — {sc.name}, {case} source, {a.trials} trials")
    print(f"seed {seed}; all cases {time.perf_counter() - t_all:.1f} s")
