"""sac_mission against sac and ha on two sets of start points: the benchmark's and the mission set.

    python benchmarks/sac_mission_eval.py [--trials 200] [--seed 2026] [--controllers ha,sac,sac_mission]
                                          [--set controllers.sac_mission.on_stall=ha ...]

* **benchmark**: the benchmark's own start points and noise streams (``draw_trials`` and
  ``trial_rng`` with the same seed), so each AUC equals ``python -m mission.benchmark
  scenarios/leo.yaml --trials N --seed S`` for that controller;
* **mission set**: ``FiberAlignMission-v0``'s start distribution at difficulty 1 (start and
  optimum shifted together, kicks off the optimum, a dimmer source), held out (its own seed
  stream, not the trainer's).

For each: the modified AUC (paper rule: 90 % of the predicted c_max, 60 min), the aligned
share and, for sac_mission, the share of attempts its policy handed on (to
``controllers.sac_mission.on_stall``: by default the model-based controller).
"""

import argparse

from mission.cli import add_set_option, scenario_with_sets
from mission.controllers.registry import make_controller
from mission.rl.agents import evaluate_mission_policy, held_out_sets

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="scenarios/leo.yaml")
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--controllers", default="ha,sac,sac_mission")
    add_set_option(ap)
    a = ap.parse_args()
    sc = scenario_with_sets(a.scenario, a.set)
    seed = sc.seed if a.seed is None else a.seed
    sets = held_out_sets(sc, a.trials, seed)
    print(f"{a.scenario}, {a.trials} trials per set, seed {seed}")
    print(f"{'controller':<12} {'set':<10} {'AUC':>6} {'aligned':>8} {'fallback':>9}")
    for name in a.controllers.split(","):
        ctrl = make_controller(name, sc)
        for set_name, rows in sets.items():
            r = evaluate_mission_policy(sc, ctrl, rows, seed)
            print(f"{name:<12} {set_name:<10} {r['auc']:6.3f} {r['aligned_fraction']:8.3f} {r['fallback_fraction']:9.3f}")
