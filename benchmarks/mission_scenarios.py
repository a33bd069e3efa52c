"""Every shipped scenario with every controller: the mission table of the README.

    python benchmarks/mission_scenarios.py [--controllers ha,sac,model,oracle] [--days 10] [--seeds 3] [--workers 2]
                                           [--set controllers.sac_mission.on_stall=model ...]

Per scenario, a sweep (:func:`mission.sweep.run_sweep`): each (seed, controller) one continuous
mission of ``--days`` days, every controller facing the same orbit, temperatures and vibrations
of a seed (named streams). Prints one Markdown row per (scenario, controller): uptime, uptime
during passes, the modified AUC of the recalibrations' alignment times, recalibrations per day
and alignment energy per day, each with its 95 % bootstrap interval over the seeds, the
lowest state of charge any seed reached, and the secure key bits per day (finite, one block per
pass; mission.reporting.key) as the mean over the seeds with the lowest and highest seed.
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mission.cli import add_set_option, scenario_with_sets  # noqa: E402
from mission.engine import orbit_period_s  # noqa: E402
from mission.sweep import run_sweep  # noqa: E402

SCENARIOS = ["leo", "dawn_dusk", "iss_like", "power_starved", "vibration_heavy", "micius_dual"]


def _ci(row, metric: str, scale: float = 1.0, digits: int = 3) -> str:
    est, lo, hi = (row[metric] * scale, row[f"{metric}_lo"] * scale, row[f"{metric}_hi"] * scale)
    if pd.isna(lo):
        return f"{est:.{digits}f}"
    return f"{est:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _key(tasks: pd.DataFrame, per_day: float) -> str:
    """Secure key bits per day (finite, one block per pass): the mean over the seeds [lowest, highest seed]."""
    if "secure_bits" not in tasks or tasks.empty:
        return "-"
    by_seed = tasks.groupby("seed_index").apply(lambda g: g.secure_bits.sum() / g.orbits.sum() * per_day,
                                                include_groups=False)
    return f"{by_seed.mean():.3g} [{by_seed.min():.3g}, {by_seed.max():.3g}]"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controllers", default="ha,sac,model,oracle")
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    ap.add_argument("--days", type=float, default=10.0)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    add_set_option(ap)  # the same change for every scenario, e.g. a controller's setting
    a = ap.parse_args()
    controllers = a.controllers.split(",")
    print("| scenario | controller | uptime | pass uptime | alignment AUC | recalibrations / day | alignment Wh / day | "
          "lowest charge | secure key bits / day |")
    print("|---|---|---|---|---|---|---|---|---|")
    t0 = time.perf_counter()
    handovers: list[str] = []
    for name in a.scenarios.split(","):
        sc = scenario_with_sets(str(ROOT / "scenarios" / f"{name}.yaml"), a.set)
        period_s = orbit_period_s(sc.orbit)
        orbits = round(a.days * 86400.0 / period_s, 1)
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "run"
            run_sweep(sc, controllers, a.seeds, orbits, None, sc.seed, out, workers=a.workers, quiet=True)
            comp = pd.read_csv(out / "comparison.csv")
            tasks = pd.read_csv(out / "tasks.csv")
            recal = pd.read_csv(out / "recalibrations.csv")
        per_day = 86400.0 / period_s
        for _, row in comp.iterrows():
            low = tasks.loc[tasks.controller == row.controller, "min_state_of_charge"].min()
            print(f"| {name} | {row.controller} | {_ci(row, 'uptime')} | {_ci(row, 'pass_uptime')} | "
                  f"{_ci(row, 'alignment_auc')} | {_ci(row, 'recal_per_orbit', per_day, 1)} | "
                  f"{_ci(row, 'alignment_Wh_per_orbit', per_day, 2)} | {low:.2f} | "
                  f"{_key(tasks[tasks.controller == row.controller], per_day)} |", flush=True)
        if "fallback_reason" in recal:  # sac_mission: how often, and why, the policy handed the window on
            own = recal[recal.controller == "sac_mission"]
            shares = own.fallback_reason.value_counts().reindex(["stall", "peak"], fill_value=0) / max(len(own), 1)
            handovers.append(f"{name}: {len(own)} recalibrations, handed on {shares.sum():.0%} "
                             f"(stalled {shares['stall']:.0%}, near the peak {shares['peak']:.0%})")
    if handovers:
        print("\nsac_mission's fallback (to controllers.sac_mission.on_stall):\n" + "\n".join(f"- {h}" for h in handovers))
    print(f"\n{len(a.scenarios.split(','))} scenarios x {len(controllers)} controllers x {a.seeds} seeds x "
          f"{a.days:g} continuous days in {time.perf_counter() - t0:.0f} s ({a.workers} workers)")


if __name__ == "__main__":
    main()
