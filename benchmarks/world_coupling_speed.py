"""Engine cost of the world's coupling (issue 22): leo as shipped against leo on the ideal Gaussian bench.

    python benchmarks/world_coupling_speed.py [--orbits 30] [--repeats 3] [--controllers oracle,ha,model]

Both missions run in this process, interleaved (world, ideal, world, ideal, ...) after a warm-up
that builds the aberration table, so that a shared machine's load hits both alike; prints the
best CPU seconds per simulated day of each and their ratio (issue 22: within 20 %). The ideal
bench is leo with ``bench.tilt`` and ``bench.aberration`` zeroed: the Gaussian scalar path, the
engine as it was before the world's coupling.
"""

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mission.engine.run import orbit_for, run_mission  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402

IDEAL = {
    "bench.tilt.static_mrad": [0.0, 0.0],
    "bench.tilt.bending_urad_per_K": [0.0, 0.0],
    "bench.tilt.knock_lever_arm_mm": None,
    "bench.aberration.spherical_waves": 0.0,
    "bench.aberration.astigmatism_waves": 0.0,
    "bench.aberration.focus_shift_um_per_K": 0.0,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orbits", type=float, default=30.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--controllers", default="oracle,ha,model")
    a = ap.parse_args()
    leo = load_scenario(str(ROOT / "scenarios" / "leo.yaml"))
    ideal = leo.replace(**IDEAL)
    orbit = orbit_for(leo, a.orbits)
    days = a.orbits * orbit.period_s / 86400.0
    for c in a.controllers.split(","):
        for sc in (leo, ideal):  # warm-up: imports, the aberration table, caches
            run_mission(sc, c, orbits=2, orbit=orbit, timeline=False)
        best = {"world": float("inf"), "ideal": float("inf")}
        for _ in range(a.repeats):
            for name, sc in (("world", leo), ("ideal", ideal)):
                t0 = time.process_time()
                run_mission(sc, c, orbits=a.orbits, orbit=orbit, timeline=False)
                best[name] = min(best[name], (time.process_time() - t0) / days)
        print(
            f"{c}: world {best['world']:.3f} s/day, ideal Gaussian bench {best['ideal']:.3f} s/day "
            f"(best of {a.repeats}, interleaved), ratio {best['world'] / best['ideal']:.2f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
