"""Every shipped scenario with every controller: the mission table of the README.

    python benchmarks/mission_scenarios.py [--controllers ha,sac,sac_alone,sac_mission,sac_mission_zero,model,oracle]
                                           [--scenarios leo,...,mismatch_strong] [--days 10] [--seeds 3] [--workers 2]
                                           [--set onboard.peak_rate_bias=0.10 ...]

Per scenario, a sweep (:func:`mission.sweep.run_sweep`): each (seed, controller) one continuous
mission of ``--days`` days, every controller facing the same orbit, temperatures and vibrations
of a seed (named streams). Prints one Markdown row per (scenario, controller): uptime, uptime
during passes, the aligned share of the recalibrations, recalibrations per day and alignment
energy per day, each with its 95 % bootstrap interval over the seeds; the longest run of
consecutive failed recalibrations of any seed (issue 22: at most 3); how many recalibrations
ended at a confirmed local peak (the on-board rule, ``onboard.local_peak_*``), the lowest
state of charge any seed reached, and the secure key bits per day (finite, one block per pass;
mission.reporting.key) as the mean over the seeds with the lowest and highest seed.

``sac_alone`` is the learned policy flying alone (``on_stall: stop``), ``sac_mission_zero`` the
same hand-over machinery as ``sac_mission`` with a policy that never moves: what ``sac_mission``
scores beyond it is what its policy adds.
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mission.cli import add_set_option, scenario_with_sets  # noqa: E402
from mission.engine import orbit_period_s  # noqa: E402
from mission.sweep import run_sweep  # noqa: E402
from mission.sweep.stats import bootstrap_ratio  # noqa: E402

SCENARIOS = ["leo", "dawn_dusk", "iss_like", "power_starved", "vibration_heavy", "micius_dual", "mismatch_strong"]
CONTROLLERS = "ha,sac,sac_alone,sac_mission,sac_mission_zero,model,oracle"
POLICY_RUNS = ("sac_mission", "sac_mission_zero", "sac_alone")


def _ci(row, metric: str, scale: float = 1.0, digits: int = 3) -> str:
    est, lo, hi = (row[metric] * scale, row[f"{metric}_lo"] * scale, row[f"{metric}_hi"] * scale)
    if pd.isna(lo):
        return f"{est:.{digits}f}"
    return f"{est:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _key(tasks: pd.DataFrame, per_day: float) -> str:
    """Secure key bits per day (finite, one block per pass): the mean over the seeds [lowest, highest seed]."""
    if "secure_bits" not in tasks or tasks.empty:
        return "-"
    by_seed = tasks.groupby("seed_index").apply(lambda g: g.secure_bits.sum() / g.orbits.sum() * per_day, include_groups=False)
    return f"{by_seed.mean():.3g} [{by_seed.min():.3g}, {by_seed.max():.3g}]"


def longest_failure_run(recal: pd.DataFrame) -> int:
    """The longest run of consecutive unaligned recalibrations in any one mission (a seed) of ``recal``."""
    worst = 0
    for _, g in recal.groupby("seed_index"):
        run = 0
        for ok in g.sort_values("start_s")["aligned"].astype(bool):
            run = 0 if ok else run + 1
            worst = max(worst, run)
    return worst


def aligned_ci(recal: pd.DataFrame, seed: int) -> str:
    """The aligned share of the recalibrations, pooled, with its 95 % bootstrap interval over the seeds."""
    if recal.empty:
        return "n/a"
    g = recal.groupby("seed_index")["aligned"].agg(["sum", "count"])
    est, lo, hi = bootstrap_ratio(g["sum"].to_numpy(float), g["count"].to_numpy(float), np.random.default_rng(seed))
    return f"{est:.3f}" if pd.isna(lo) else f"{est:.3f} [{lo:.3f}, {hi:.3f}]"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controllers", default=CONTROLLERS)
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    ap.add_argument("--days", type=float, default=10.0)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--csv", default=None, help="also write the table's numbers (one row per scenario x controller) here")
    add_set_option(ap)  # the same change for every scenario, e.g. a controller's setting
    a = ap.parse_args()
    controllers = a.controllers.split(",")
    print(
        "| scenario | controller | uptime | pass uptime | aligned | recalibrations / day | alignment Wh / day | "
        "longest failed run | local peaks | lowest charge | secure key bits / day |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    t0 = time.perf_counter()
    handovers: list[str] = []
    rows: list[dict] = []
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
            own = recal[recal.controller == row.controller]
            fails = longest_failure_run(own)
            peaks = int(own["local_peak"].astype(bool).sum()) if "local_peak" in own else 0
            print(
                f"| {name} | {row.controller} | {_ci(row, 'uptime')} | {_ci(row, 'pass_uptime')} | "
                f"{aligned_ci(own, sc.seed)} | {_ci(row, 'recal_per_orbit', per_day, 1)} | "
                f"{_ci(row, 'alignment_Wh_per_orbit', per_day, 2)} | {fails} | {peaks} of {len(own)} | {low:.2f} | "
                f"{_key(tasks[tasks.controller == row.controller], per_day)} |",
                flush=True,
            )
            rows.append(
                {
                    "scenario": name,
                    "controller": row.controller,
                    "uptime": row.uptime,
                    "uptime_lo": row.uptime_lo,
                    "uptime_hi": row.uptime_hi,
                    "pass_uptime": row.pass_uptime,
                    "aligned_fraction": own["aligned"].astype(bool).mean() if len(own) else np.nan,
                    "recal_per_day": row.recal_per_orbit * per_day,
                    "alignment_Wh_per_day": row.alignment_Wh_per_orbit * per_day,
                    "longest_failed_run": fails,
                    "local_peaks": peaks,
                    "recalibrations": len(own),
                }
            )
        if "fallback_reason" in recal:  # how often, and why, each policy handed the window on
            for ctrl in POLICY_RUNS:
                own = recal[recal.controller == ctrl]
                if own.empty:
                    continue
                shares = own.fallback_reason.value_counts().reindex(["stall", "peak"], fill_value=0) / len(own)
                handovers.append(
                    f"{name} {ctrl}: {len(own)} recalibrations, handed on {shares.sum():.0%} "
                    f"(stalled {shares['stall']:.0%}, near the peak {shares['peak']:.0%})"
                )
    if handovers:
        print("\nThe policies' hand-overs (sac_alone: 'handed on' = gave the window back):\n" + "\n".join(f"- {h}" for h in handovers))
    if a.csv:
        pd.DataFrame(rows).to_csv(a.csv, index=False)
    print(
        f"\n{len(a.scenarios.split(','))} scenarios x {len(controllers)} controllers x {a.seeds} seeds x "
        f"{a.days:g} continuous days in {time.perf_counter() - t0:.0f} s ({a.workers} workers)"
    )


if __name__ == "__main__":
    main()
