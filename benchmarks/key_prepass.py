"""Secure key per day with and without the pre-pass check (``schedule.prepass_check``), per controller.

    python benchmarks/key_prepass.py [--scenarios leo,vibration_heavy] [--controllers ha,model] [--days 3] [--seeds 2]

Each (scenario, controller, seed) flies the same mission twice, the check off and on (the
pre-pass counts draw from their own stream, so every other draw is the same); prints key per
day (finite, one block per pass), uptime during passes and recalibrations per day, the mean over
the seeds, and the ratio on/off of the key.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mission.engine import orbit_for, orbit_period_s, run_mission  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="leo,vibration_heavy")
    ap.add_argument("--controllers", default="ha,model")
    ap.add_argument("--days", type=float, default=3.0)
    ap.add_argument("--seeds", type=int, default=2)
    a = ap.parse_args()
    print("| scenario | controller | key/day, check off | key/day, check on | on / off | pass uptime off → on | recalibrations/day off → on |")
    print("|---|---|---|---|---|---|---|")
    t0 = time.perf_counter()
    for name in a.scenarios.split(","):
        base = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
        orbits = round(a.days * 86400.0 / orbit_period_s(base.orbit), 1)
        orbit = orbit_for(base, orbits)
        on = base.replace(**{"schedule.prepass_check": True})
        for ctl in a.controllers.split(","):
            rows = {False: [], True: []}
            for k in range(a.seeds):
                for flag, sc in ((False, base), (True, on)):
                    s = run_mission(sc, ctl, base.seed + k, orbits, orbit, timeline=False).summary
                    rows[flag].append((s["secure_bits_per_day"], s["pass_uptime"], s["recalibrations"] / a.days))
            off_m, on_m = np.mean(rows[False], axis=0), np.mean(rows[True], axis=0)
            ratio = on_m[0] / off_m[0] if off_m[0] > 0 else float("nan")
            print(
                f"| {name} | {ctl} | {off_m[0]:.4g} | {on_m[0]:.4g} | {ratio:.3f} | {off_m[1]:.3f} → {on_m[1]:.3f} | {off_m[2]:.1f} → {on_m[2]:.1f} |",
                flush=True,
            )
    print(f"\n{a.days:g} days x {a.seeds} seeds in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
